"""Speech as sound in the simulator: one full dialogue with Gargamel in speech:=audio mode.

sim.launch (default world, speech:=audio: the bridge keeps answers off /speech/heard, the
people_voice node speaks them in room noise at 20 dB on /speech/audio) with the robot placed
0.7 m in front of Gargamel, and the robot's listener (pocketsphinx) turning the sound into
/speech/heard. The test plays the brain's part with brain.dialogue's own Conversation (ask,
re-ask after a failed attempt, then the operator), with the brain's reply time-out in sim time;
the dialogue must reach Gargamel's true preferences (dark, long) without the operator. The
simulator runs at real time so that sim and wall time agree, as in a mission; the camera is
small and slow to keep the 2-core machine free for the recogniser. The greeter writes the
robot's questions as WAV files into the same speech folder as the people's answers.
rostest erazem_tests speech_audio_dialogue.test starts the nodes so.
"""

import math
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from support import REPO_ROOT, Nodes, wait_until

pytestmark = pytest.mark.integration

DISTANCE_M = 0.7
REPLY_TIMEOUT_S = yaml.safe_load((REPO_ROOT / "catkin_ws/src/brain/config/brain.yaml").read_text())[
    "reply_timeout_s"
]
WALL_LIMIT_S = 150.0


@pytest.fixture(scope="module")
def speech(ros_node):
    from std_msgs.msg import String

    from erazem_msgs.msg import Audio
    from erazem_world.loader import load_world

    rospy = ros_node
    gargamel = next(p for p in load_world("default").people if p.id == "gargamel")
    x = gargamel.x + DISTANCE_M * math.cos(gargamel.yaw)
    y = gargamel.y + DISTANCE_M * math.sin(gargamel.yaw)
    speech_dir = Path(rospy.get_param("/greeter/output_dir"))
    assert Path(rospy.get_param("/people_voice/output_dir")) == speech_dir / "people"
    start = [float(v) for v in rospy.get_param("/pybullet_bridge/start_pose").split()]
    assert start == pytest.approx([x, y, gargamel.yaw + math.pi], abs=2e-3), (
        "start_pose: 0.7 m before Gargamel"
    )
    heard, audio = [], []
    rospy.Subscriber(
        "/speech/heard", String, lambda m: heard.append((rospy.get_time(), m.data)), queue_size=20
    )
    rospy.Subscriber("/speech/audio", Audio, audio.append, queue_size=20, buff_size=2**22)
    sim, listener, greeter = Nodes("/pybullet_bridge", "/people_voice"), Nodes("/listener"), Nodes("/greeter")
    assert wait_until(lambda: rospy.get_time() > 1.0, 90.0) and sim.alive(), sim.log_tail()
    say = rospy.Publisher("/greeter/say", String, queue_size=5)
    bad = rospy.Publisher("/speech/audio", Audio, queue_size=5)
    ready = wait_until(
        lambda: (
            say.get_num_connections() > 1
            and "/listener" in _subscribers()
            and "/greeter" in _subscribers("/greeter/say")
        ),
        60.0,
    )
    assert ready, f"bridge, listener or greeter not up:\n{sim.log_tail()}\n{listener.log_tail()}"
    yield {
        "rospy": rospy,
        "say": say,
        "bad": bad,
        "heard": heard,
        "audio": audio,
        "dir": speech_dir,
        "sim": sim,
        "listener": listener,
        "gargamel": gargamel,
        "greeter": greeter,
    }
    assert sim.alive(), sim.log_tail()
    assert listener.alive(), listener.log_tail()
    assert greeter.alive(), greeter.log_tail()


def _subscribers(topic: str = "/speech/audio") -> list[str]:
    import rosgraph

    _, subscribers, _ = rosgraph.Master("/test").getSystemState()
    return next((nodes for name, nodes in subscribers if name == topic), [])


def _publishers(topic: str) -> list[str]:
    import rosgraph

    publishers, _, _ = rosgraph.Master("/test").getSystemState()
    return next((nodes for name, nodes in publishers if name == topic), [])


def test_a_dialogue_with_gargamel_by_sound_reaches_his_preferences(speech):
    from std_msgs.msg import String

    from brain.dialogue import Conversation, Preferences

    rospy, heard = speech["rospy"], speech["heard"]
    conversation = Conversation("preferences")
    started = time.monotonic()
    log = []
    outcome = None
    while not conversation.done and conversation.phase == "spoken":
        assert time.monotonic() - started < WALL_LIMIT_S, f"the dialogue took too long: {log}"
        question = conversation.next_utterance()
        count, asked_at = len(heard), rospy.get_time()
        speech["say"].publish(String(data=question))
        got = wait_until(
            lambda n=count, t0=asked_at: len(heard) > n or rospy.get_time() > t0 + REPLY_TIMEOUT_S, 60.0, 0.02
        )
        assert got, "sim time stopped"
        if len(heard) > count:
            t, text = heard[count]
            outcome = conversation.on_heard(text)
            log.append((question, text, round(t - asked_at, 2), outcome.status))
        else:
            outcome = conversation.on_timeout()
            log.append((question, None, REPLY_TIMEOUT_S, outcome.status))
    print("dialogue:", *log, sep="\n  ")
    assert outcome is not None and outcome.status == "answered", f"not answered by speech: {log}"
    prefs = speech["gargamel"].preferences
    assert outcome.value == Preferences(prefs["hair_colour"], prefs["hairstyle"]), log
    # nothing but audio reached the robot: the listener is the only one saying what was heard
    assert _publishers("/speech/heard") == ["/listener"]
    assert speech["audio"] and all(m.sample_rate == 16000 and len(m.data) > 8000 for m in speech["audio"])
    wavs = sorted((speech["dir"] / "people").glob("*_gargamel_*.wav"))
    assert len(wavs) == len(speech["audio"]), "one WAV per utterance in <speech_dir>/people"
    # the robot's questions beside them: the greeter's WAV files in <speech_dir>
    assert wait_until(lambda: len(list(speech["dir"].glob("*_hello_gargamel_*.wav"))) >= 1, 20.0), speech[
        "greeter"
    ].log_tail()


def test_the_listener_survives_unusable_sound(speech):
    from erazem_msgs.msg import Audio

    heard = speech["heard"]
    count = len(heard)
    speech["bad"].publish(Audio(sample_rate=8000, data=[0] * 8000))
    speech["bad"].publish(Audio(sample_rate=16000, data=[]))
    speech["bad"].publish(Audio(sample_rate=16000, data=np.zeros(16000, dtype=np.int16).tolist()))
    time.sleep(3.0)
    assert speech["listener"].alive(), speech["listener"].log_tail()
    assert all(text == "" for _, text in heard[count:]), "silence is heard as nothing"
    assert "8000 Hz" in speech["listener"].log_text()
