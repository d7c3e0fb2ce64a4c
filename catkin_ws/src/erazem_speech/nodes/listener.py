#!/usr/bin/env python3
"""listener (robot side): what the microphone hears (/speech/audio) as text on /speech/heard.

Each erazem_msgs/Audio message is one utterance; the recogniser (pocketsphinx,
erazem_speech.recogniser, mode chosen in config/listener.yaml) decodes it in the
subscriber's thread and the words go out as std_msgs/String, lower case. The
robot's own questions (/greeter/say) set the topic whose language model decodes
the answers that follow (vocabulary.question_topic; a sentence that asks nothing
keeps the topic). Each recognition has a confidence (recogniser.answer_confidence):
at or above ~sure_confidence the words go to /speech/heard, at or above
~unsure_confidence to /speech/heard_unsure (the brain confirms a yes/no that
matters and asks again otherwise); below, and when nothing was recognised, an
empty string goes to /speech/heard when ~publish_empty is true, so the brain asks
again at once instead of waiting for its reply time-out. Sound that cannot be used (empty, another sample rate) is a
throttled warning naming the problem; the node keeps listening.
"""

from __future__ import annotations

import numpy as np
import rospy
from std_msgs.msg import String

from erazem_msgs.msg import Audio
from erazem_ros.node import private_params
from erazem_ros.params import load_configs
from erazem_speech.recogniser import (
    ListenerNodeConfig,
    Recogniser,
    RecogniserConfig,
    RecogniserError,
    default_work_dir,
    grade,
)
from erazem_speech.vocabulary import question_topic
from erazem_voice.audio import AudioError

WARN_PERIOD_S = 2.0


class Listener:
    """Audio message in, recognised words out."""

    def __init__(
        self,
        recogniser: Recogniser,
        publishers: dict[str, rospy.Publisher],
        publish_empty: bool,
        thresholds: tuple[float, float],
    ):
        self.recogniser = recogniser
        self.publishers = publishers  # "sure" and "unsure"
        self.publish_empty = publish_empty
        self.sure_at, self.unsure_at = thresholds
        grade(0.0, self.sure_at, self.unsure_at)  # a ValueError for thresholds out of order
        self.heard = 0
        self.topic: str | None = None

    def on_question(self, msg: String) -> None:
        """The robot asked something: answers are decoded with that question's model from now on."""
        topic = question_topic(msg.data)
        if topic is not None and topic != self.topic:
            self.topic = topic
            rospy.logdebug("listener: answers to %r are decoded as %s", msg.data, topic)

    def on_audio(self, msg: Audio) -> None:
        samples = np.asarray(msg.data, dtype=np.int16)
        try:
            result = self.recogniser.recognise(samples, int(msg.sample_rate), topic=self.topic)
        except AudioError as error:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"listener: ignored /speech/audio message: {error}")
            return
        except RuntimeError as error:  # pocketsphinx refused the utterance
            rospy.logwarn_throttle(WARN_PERIOD_S, f"listener: the recogniser failed on an utterance: {error}")
            return
        self.heard += 1
        how = grade(result.confidence, self.sure_at, self.unsure_at) if result.text else "rejected"
        rospy.loginfo(
            "listener: heard %r (%s, confidence %.2f: %s) in %.2f s (%.1f s of sound, stamp %.2f)",
            result.text,
            self.topic or "any topic",
            result.confidence,
            how,
            result.seconds,
            result.audio_s,
            msg.header.stamp.to_sec(),
        )
        if how != "rejected":
            self.publishers[how].publish(String(data=result.text))
        elif self.publish_empty:
            self.publishers["sure"].publish(String(data=""))


def main() -> None:
    rospy.init_node("listener")
    params = private_params("listener", ListenerNodeConfig, RecogniserConfig)
    try:
        node, config = load_configs(params, ListenerNodeConfig, RecogniserConfig)
        recogniser = Recogniser(config, default_work_dir())
        publishers = {
            how: rospy.Publisher(topic, String, queue_size=10)
            for how, topic in (("sure", node.heard_topic), ("unsure", node.unsure_topic))
        }
        thresholds = (node.sure_confidence, node.unsure_confidence)
        listener = Listener(recogniser, publishers, node.publish_empty, thresholds)
    except (RecogniserError, ValueError) as error:
        rospy.logfatal(f"listener cannot start: {error}")
        raise SystemExit(1) from error
    rospy.Subscriber(node.audio_topic, Audio, listener.on_audio, queue_size=5, buff_size=2**22)
    rospy.Subscriber(node.question_topic, String, listener.on_question)
    rospy.loginfo(
        "listener: recognising %s with pocketsphinx (%s) to %s",
        node.audio_topic,
        config.mode,
        node.heard_topic,
    )
    rospy.spin()


if __name__ == "__main__":
    main()
