"""The two speech nodes' message handling, without a ROS master: bad input is a warning, not a crash."""

import importlib.util
import json
import shutil

import numpy as np
import pytest
from std_msgs.msg import String

from erazem_msgs.msg import Audio
from erazem_voice.audio import SAMPLE_RATE
from pybullet_bridge.speaker import PeopleVoices, RoomConfig
from support import REPO_ROOT

NODES = {
    "listener": REPO_ROOT / "catkin_ws/src/erazem_speech/nodes",
    "people_voice": REPO_ROOT / "catkin_ws/src/pybullet_bridge/nodes",  # sim side: it reads /sim/events
}


@pytest.fixture(autouse=True)
def ros_time():
    """rospy's throttled logging reads ROS time; without init_node it has to be switched on."""
    import rospy.rostime

    rospy.rostime.set_rostime_initialized(True)
    yield
    rospy.rostime.set_rostime_initialized(False)


def load(name):
    spec = importlib.util.spec_from_file_location(f"speech_node_{name}", NODES[name] / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class FakePublisher:
    def __init__(self):
        self.messages = []

    def publish(self, msg):
        self.messages.append(msg)


class FakeRecogniser:
    def __init__(self, text, confidence=0.9):
        self.text = text
        self.confidence = confidence
        self.topics_used = []

    def recognise(self, samples, rate, topic=None):
        from erazem_speech.recogniser import Recognition
        from erazem_voice.audio import check_audio

        check_audio(samples, rate)
        self.topics_used.append(topic)
        return Recognition(self.text, 0.01, len(samples) / rate, self.confidence)


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed")
def test_people_voice_speaks_answered_events_and_ignores_the_rest(tmp_path):
    node_module = load("people_voice")
    publisher = FakePublisher()
    voices = PeopleVoices({"gargamel": "gargamel"}, room=RoomConfig(snr_db=20.0), seed=1)
    node = node_module.PeopleVoiceNode(voices, publisher, tmp_path)
    for data in ("not json", json.dumps([1, 2]), json.dumps({"event": "collision"})):
        node.on_event(String(data=data))
    node.on_event(String(data=json.dumps({"event": "answered", "who": "gargamel"})))  # no text
    assert publisher.messages == []
    event = {"event": "answered", "who": "gargamel", "text": "Dark hair, long please", "time": 12.5}
    node.on_event(String(data=json.dumps(event)))
    (audio,) = publisher.messages
    assert audio.sample_rate == SAMPLE_RATE and len(audio.data) > SAMPLE_RATE
    assert audio.header.stamp.to_sec() == pytest.approx(12.5)
    assert [p.name for p in tmp_path.iterdir()] == ["001_gargamel_dark_hair_long_please.wav"]


THRESHOLDS = (0.65, 0.3)  # sure_confidence, unsure_confidence


def test_listener_publishes_words_and_survives_bad_sound():
    node_module = load("listener")
    publisher = FakePublisher()
    publishers = {"sure": publisher, "unsure": FakePublisher()}
    listener = node_module.Listener(FakeRecogniser("long dark hair"), publishers, True, THRESHOLDS)
    listener.on_audio(Audio(sample_rate=8000, data=[0] * 8000))
    listener.on_audio(Audio(sample_rate=SAMPLE_RATE, data=[]))
    assert publisher.messages == []
    listener.on_audio(Audio(sample_rate=SAMPLE_RATE, data=np.zeros(SAMPLE_RATE, dtype=np.int16).tolist()))
    assert [m.data for m in publisher.messages] == ["long dark hair"]
    assert listener.recogniser.topics_used[-1] is None  # no question asked yet: the whole domain
    listener.on_question(String(data="Hello, what is your favourite colour?"))
    listener.on_question(String(data="I could not understand the answer. I will ask my operator."))
    listener.on_audio(Audio(sample_rate=SAMPLE_RATE, data=[0] * SAMPLE_RATE))
    assert listener.recogniser.topics_used[-1] == "colour"  # an announcement keeps the topic
    quiet = node_module.Listener(FakeRecogniser(""), publishers, False, THRESHOLDS)
    quiet.on_audio(Audio(sample_rate=SAMPLE_RATE, data=[0] * SAMPLE_RATE))
    assert len(publisher.messages) == 2


@pytest.mark.parametrize(
    "confidence, sure, unsure",
    [(0.9, ["yes"], []), (0.65, ["yes"], []), (0.5, [], ["yes"]), (0.3, [], ["yes"]), (0.1, [""], [])],
)
def test_listener_sends_each_answer_by_its_confidence(confidence, sure, unsure):
    node_module = load("listener")
    publishers = {"sure": FakePublisher(), "unsure": FakePublisher()}
    listener = node_module.Listener(FakeRecogniser("yes", confidence), publishers, True, THRESHOLDS)
    listener.on_audio(Audio(sample_rate=SAMPLE_RATE, data=[0] * SAMPLE_RATE))
    assert [m.data for m in publishers["sure"].messages] == sure
    assert [m.data for m in publishers["unsure"].messages] == unsure


def test_listener_refuses_thresholds_out_of_order():
    node_module = load("listener")
    with pytest.raises(ValueError, match="unsure_at <= sure_at"):
        node_module.Listener(FakeRecogniser("yes"), {}, True, (0.3, 0.65))
