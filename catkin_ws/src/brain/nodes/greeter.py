#!/usr/bin/env python3
"""greeter: speak every sentence on /greeter/say with espeak-ng, and log it.

The subscriber callback only logs and queues the sentence; a worker thread
speaks them in order (espeak-ng takes about as long as the sentence lasts when
playing on a device), so the callback never blocks. Without a sound device
each sentence becomes one WAV file in ~output_dir. A missing espeak-ng binary
is reported once and the node keeps logging sentences. Parameters:
config/greeter.yaml.
"""

from __future__ import annotations

import queue
import threading

import rospy
from std_msgs.msg import String

from brain.voice import GreeterConfig, Voice, VoiceError, default_output_dir
from erazem_ros.node import private_params
from erazem_ros.params import load_config


class Greeter:
    """Logs each sentence at once and speaks it on a worker thread."""

    def __init__(self, voice: Voice, queue_size: int):
        self.voice = voice
        self.sentences: queue.Queue[str] = queue.Queue(maxsize=queue_size)
        self.can_speak = voice.problem() is None
        self.worker = threading.Thread(target=self._speak_forever, name="greeter-voice", daemon=True)
        self.worker.start()

    def on_say(self, msg: String) -> None:
        """Log the sentence and hand it to the worker; a full queue drops it with a warning."""
        rospy.loginfo("greeter says: %s", msg.data)
        if not self.can_speak:
            return
        try:
            self.sentences.put_nowait(msg.data)
        except queue.Full:
            rospy.logwarn("greeter: %d sentences waiting, not speaking %r", self.sentences.qsize(), msg.data)

    def _speak_forever(self) -> None:
        while not rospy.is_shutdown():
            try:
                text = self.sentences.get(timeout=0.5)
            except queue.Empty:
                continue
            try:
                path = self.voice.speak(text)
            except VoiceError as error:
                rospy.logerr("greeter: %s", error)
                continue
            if path is not None:
                rospy.logdebug("greeter: wrote %s", path)


def main() -> None:
    rospy.init_node("greeter")
    try:
        params = load_config(GreeterConfig, private_params("greeter", GreeterConfig))
    except ValueError as error:
        rospy.logfatal("greeter: bad configuration: %s", error)
        raise SystemExit(1) from error
    config = params.voice_config(default_output_dir())
    voice = Voice(config)
    problem = voice.problem()
    if problem is not None:
        rospy.logerr("greeter: %s", problem)
    elif voice.sink == "wav":
        rospy.loginfo("greeter: no sound device in use, one WAV file per sentence in %s", voice.output_dir)
    else:
        rospy.loginfo("greeter: speaking on the sound device")
    greeter = Greeter(voice, params.queue_size)
    rospy.Subscriber(params.topic, String, greeter.on_say, queue_size=20)
    rospy.spin()


if __name__ == "__main__":
    main()
