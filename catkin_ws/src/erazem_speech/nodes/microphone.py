#!/usr/bin/env python3
"""microphone (robot side): a sound card's input as utterances on /speech/audio.

With `speech:=microphone` (launch/final_task.launch) a person answers the robot by voice: this
node captures the default (or ~device) input through sounddevice, cuts the sound into
utterances (erazem_speech.utterances: the room's noise floor, a start and an end threshold) and
publishes each as one erazem_msgs/Audio (16 kHz mono int16), the message the simulator's
people_voice sends, so the listener recognises it the same way. Without a sound library or an
input device the node ends at once with an error that says what is missing. Parameters:
config/microphone.yaml.
"""

from __future__ import annotations

import queue

import numpy as np
import rospy

from erazem_msgs.msg import Audio
from erazem_speech.microphone import MicrophoneError, find_input_device, sound_library
from erazem_speech.utterances import Segmenter, SegmenterConfig
from erazem_voice.audio import SAMPLE_RATE, resample, to_int16


class MicrophoneNode:
    """Blocks of captured sound in, one Audio message per utterance out."""

    def __init__(self, segmenter: Segmenter, publisher: rospy.Publisher, capture_rate: int):
        self.segmenter = segmenter
        self.publisher = publisher
        self.capture_rate = capture_rate
        self.sent = 0

    def on_block(self, samples: np.ndarray) -> None:
        for utterance in self.segmenter.feed(samples):
            self.publish(utterance)

    def publish(self, utterance: np.ndarray) -> None:
        pcm = to_int16(resample(utterance, self.capture_rate, SAMPLE_RATE))
        audio = Audio(sample_rate=SAMPLE_RATE, data=pcm.tolist())
        audio.header.stamp = rospy.Time.now()
        audio.header.frame_id = "microphone"
        self.publisher.publish(audio)
        self.sent += 1
        rospy.loginfo("microphone: utterance %d, %.1f s", self.sent, len(pcm) / SAMPLE_RATE)


def main() -> None:
    rospy.init_node("microphone")
    params = rospy.get_param("~")
    try:
        config = SegmenterConfig(**params.get("segmenter", {}))
        library = sound_library()
        device = find_input_device(library, params.get("device") or None, SAMPLE_RATE)
    except (MicrophoneError, ValueError, TypeError) as error:
        rospy.logfatal(f"microphone cannot start: {error}")
        raise SystemExit(1) from error
    publisher = rospy.Publisher(str(params.get("audio_topic", "/speech/audio")), Audio, queue_size=10)
    node = MicrophoneNode(Segmenter(config, device.rate), publisher, device.rate)
    blocks: queue.Queue[np.ndarray] = queue.Queue(maxsize=200)

    def on_sound(indata, frames, time_info, status) -> None:  # PortAudio's thread: queue it only
        if status:
            rospy.logwarn_throttle(5.0, f"microphone: {status}")
        try:
            blocks.put_nowait(indata[:, 0].copy())
        except queue.Full:
            rospy.logwarn_throttle(5.0, "microphone: blocks dropped (the node is too slow)")

    block = int(round(float(params.get("block_s", 0.1)) * device.rate))
    try:
        stream = library.InputStream(
            samplerate=device.rate,
            channels=1,
            dtype="int16",
            device=device.index,
            blocksize=block,
            callback=on_sound,
        )
    except Exception as error:  # PortAudio's own error type: the card refused to open
        rospy.logfatal(f"microphone cannot open {device.name}: {error}")
        raise SystemExit(1) from error
    rospy.loginfo("microphone: %s at %d Hz -> %s", device.name, device.rate, publisher.resolved_name)
    with stream:
        while not rospy.is_shutdown():
            try:
                node.on_block(blocks.get(timeout=0.5))
            except queue.Empty:
                continue


if __name__ == "__main__":
    main()
