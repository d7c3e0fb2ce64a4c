#!/usr/bin/env python3
"""people_voice (simulator side): the people's answers as sound on /speech/audio.

With `speech:=audio` the bridge no longer publishes text on /speech/heard; this
node takes each `answered` event of /sim/events (the person's id and words),
speaks it in that person's espeak-ng voice, mixes room noise at ~snr_db and
publishes one erazem_msgs/Audio (16 kHz mono int16, stamped with the event's sim
time) per answer. Each utterance, as heard, is also written to ~output_dir as
NNN_<person>_<words>.wav. A bad event or a synthesis failure is a throttled
warning, never the end of the node. Parameters: config/people_voice.yaml.
"""

from __future__ import annotations

import json
from pathlib import Path

import rospy
from std_msgs.msg import String

from erazem_msgs.msg import Audio
from erazem_voice.audio import SAMPLE_RATE, write_wav
from erazem_voice.files import next_index, wav_name
from erazem_voice.voices import SynthesisError
from erazem_world.loader import load_world
from erazem_world.world import WorldError
from pybullet_bridge.speaker import PeopleVoices, RoomConfig, parse_voices

WARN_PERIOD_S = 2.0


class PeopleVoiceNode:
    """Converts `answered` events to Audio messages and WAV files."""

    def __init__(self, voices: PeopleVoices, publisher: rospy.Publisher, output_dir: Path | None):
        self.voices = voices
        self.publisher = publisher
        self.output_dir = output_dir
        self.index = next_index(output_dir) if output_dir is not None else 1

    def on_event(self, msg: String) -> None:
        try:
            event = json.loads(msg.data)
        except (TypeError, ValueError) as error:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"people_voice: /sim/events message is not JSON: {error}")
            return
        if not isinstance(event, dict) or event.get("event") != "answered":
            return
        who, text = event.get("who"), event.get("text")
        if not isinstance(who, str) or not isinstance(text, str) or not text.strip():
            rospy.logwarn_throttle(WARN_PERIOD_S, f"people_voice: 'answered' without who/text: {msg.data!r}")
            return
        try:
            samples = self.voices.utterance(who, text)
        except (SynthesisError, ValueError) as error:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"people_voice: cannot speak {text!r} for {who}: {error}")
            return
        audio = Audio(sample_rate=SAMPLE_RATE, data=samples.tolist())
        stamp = event.get("time")
        audio.header.stamp = (
            rospy.Time.from_sec(float(stamp)) if isinstance(stamp, (int, float)) else rospy.Time.now()
        )
        audio.header.frame_id = "microphone"
        self.publisher.publish(audio)
        rospy.loginfo("people_voice: %s says %r (%.1f s of sound)", who, text, len(samples) / SAMPLE_RATE)
        self._save(who, text, samples)

    def _save(self, who: str, text: str, samples) -> None:
        if self.output_dir is None:
            return
        try:
            write_wav(self.output_dir / wav_name(self.index, f"{who} {text}"), samples, SAMPLE_RATE)
            self.index += 1
        except OSError as error:
            rospy.logwarn_throttle(
                WARN_PERIOD_S, f"people_voice: cannot write a WAV in {self.output_dir}: {error}"
            )


def _output_dir(param: str) -> Path | None:
    if param == "none":
        return None
    if param:
        return Path(param).expanduser()
    import os

    return Path(os.environ.get("ROS_HOME", "/tmp")) / "people_voice"


def main() -> None:
    rospy.init_node("people_voice")
    try:
        world = load_world(str(rospy.get_param("~world", "default")))
        room = RoomConfig(
            snr_db=float(rospy.get_param("~snr_db", 20.0)),
            pad_s=float(rospy.get_param("~pad_s", 0.3)),
            hum_share=float(rospy.get_param("~hum_share", 0.1)),
            hum_hz=float(rospy.get_param("~hum_hz", 50.0)),
        )
        voices = PeopleVoices(
            {p.id: p.role for p in world.people},
            parse_voices(rospy.get_param("~voices")),
            room,
            seed=int(rospy.get_param("~seed", 1)),
            binary=str(rospy.get_param("~binary", "espeak-ng")),
        )
    except (KeyError, WorldError, ValueError, FileNotFoundError) as error:
        rospy.logfatal(f"people_voice cannot start: {error}")
        raise SystemExit(1) from error
    for person in world.people:
        rospy.loginfo("people_voice: %s (%s) speaks as %s", person.id, person.role, voices.voice(person.id))
    output_dir = _output_dir(str(rospy.get_param("~output_dir", "")).strip())
    publisher = rospy.Publisher(str(rospy.get_param("~audio_topic", "/speech/audio")), Audio, queue_size=10)
    node = PeopleVoiceNode(voices, publisher, output_dir)
    rospy.Subscriber("/sim/events", String, node.on_event, queue_size=50)
    rospy.loginfo("people_voice: room noise at %.1f dB SNR; WAV files in %s", room.snr_db, output_dir)
    rospy.spin()


if __name__ == "__main__":
    main()
