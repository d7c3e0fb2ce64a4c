"""Speech as sound in the simulator: one full dialogue with Gargamel in speech:=audio mode.

The last two tests speak to the listener themselves (synthesised audio on /speech/audio, between
the questions): a mumble must be asked again, and a yes heard with low confidence (on
/speech/heard_unsure) must be confirmed before the verdict is taken.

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
    heard, unsure, audio = [], [], []
    rospy.Subscriber(
        "/speech/heard", String, lambda m: heard.append((rospy.get_time(), m.data)), queue_size=20
    )
    rospy.Subscriber(
        "/speech/heard_unsure", String, lambda m: unsure.append((rospy.get_time(), m.data)), queue_size=20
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
        "unsure": unsure,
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
    from brain.dialogue import Conversation, Preferences

    conversation = Conversation("preferences")
    started = time.monotonic()
    log = []
    outcome = None
    while not conversation.done and conversation.phase == "spoken":
        assert time.monotonic() - started < WALL_LIMIT_S, f"the dialogue took too long: {log}"
        question = conversation.next_utterance()
        reply = _ask(speech, question, REPLY_TIMEOUT_S)  # real time: sim and wall seconds agree
        outcome = conversation.on_timeout() if reply is None else conversation.on_heard(*reply)
        log.append((question, reply, outcome.status))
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


def _speak(speech, text: str, voice, snr_db: float, seed: int) -> None:
    """Publish one utterance in room noise on /speech/audio, as people_voice would."""
    from erazem_msgs.msg import Audio
    from erazem_voice.audio import SAMPLE_RATE, mix_at_snr, room_noise, to_int16
    from erazem_voice.voices import synthesise

    clean = synthesise(text, voice)
    noise = room_noise(len(clean) + int(0.6 * SAMPLE_RATE), np.random.default_rng(seed))
    samples = to_int16(mix_at_snr(clean, noise, snr_db, lead_s=0.3))
    speech["bad"].publish(Audio(sample_rate=SAMPLE_RATE, data=samples.tolist()))


def _next_reply(speech, action, timeout_s: float = 30.0):
    """Run action(), then wait for the listener's next delivery: (text, sure) or None."""
    heard, unsure = speech["heard"], speech["unsure"]
    counts = len(heard), len(unsure)
    action()
    if not wait_until(lambda: len(heard) > counts[0] or len(unsure) > counts[1], timeout_s, 0.05):
        return None
    time.sleep(0.3)  # a second delivery would be a defect: let it arrive before looking
    new = [(t, text, True) for t, text in heard[counts[0] :]] + [
        (t, x, False) for t, x in unsure[counts[1] :]
    ]
    assert len(new) == 1, f"one utterance, one delivery: {new}"
    return new[0][1], new[0][2]


def _ask(speech, question: str, timeout_s: float = 30.0):
    from std_msgs.msg import String

    return _next_reply(speech, lambda: speech["say"].publish(String(data=question)), timeout_s)


def test_a_mumble_is_not_taken_but_asked_again(speech):
    from brain.dialogue import GARGAMEL_PREFERENCES_REASK, Conversation, Preferences
    from erazem_voice.voices import VoiceSpec

    conversation = Conversation("preferences")
    assert _ask(speech, conversation.next_utterance()) is not None  # the listener decodes preferences now
    reply = _next_reply(speech, lambda: _speak(speech, "uhm... mmh", VoiceSpec("en-us+m3", 30, 150), 20.0, 3))
    assert reply is not None, speech["listener"].log_tail()
    outcome = conversation.on_heard(reply[0], reply[1])
    assert (outcome.status, outcome.say, conversation.value) == (
        "ask_again",
        GARGAMEL_PREFERENCES_REASK,
        None,
    ), reply
    for _ in range(2):  # the re-ask, to Gargamel himself (the operator after a second failure)
        reply = _ask(speech, conversation.next_utterance())
        assert reply is not None, speech["listener"].log_tail()
        outcome = conversation.on_heard(*reply)
        if conversation.done or conversation.phase == "manual":
            break
    prefs = speech["gargamel"].preferences
    assert outcome.status == "answered", (reply, outcome)
    assert outcome.value == Preferences(prefs["hair_colour"], prefs["hairstyle"])


def test_a_yes_heard_with_low_confidence_is_confirmed_before_it_is_taken(speech):
    from brain.dialogue import Conversation
    from erazem_voice.voices import VoiceSpec

    gargamel_voice = VoiceSpec("en-us+m3", 30, 150)
    assert _ask(speech, "Can you hear me, yes or no?") is not None  # the listener decodes yes/no now
    # measured: this yes in 3 dB of room noise (seed 1) is heard as "yes i like", confidence 0.55
    reply = _next_reply(speech, lambda: _speak(speech, "Yes, I like her", gargamel_voice, 3.0, 1))
    assert reply is not None and reply[1] is False, f"not on /speech/heard_unsure: {reply}"
    conversation = Conversation("judge")
    outcome = conversation.on_heard(*reply)
    assert outcome.status == "ask_again" and conversation.value is None, outcome
    assert outcome.say.startswith("I understood yes: you like her."), outcome.say
    reply = _next_reply(speech, lambda: _speak(speech, "Yes, I like her", gargamel_voice, 30.0, 2))
    assert reply is not None
    outcome = conversation.on_heard(*reply)
    assert (outcome.status, outcome.value) == ("answered", True), (reply, outcome)
    assert "confirmed" in outcome.reason
