"""speech:=microphone without a sound card: synthesised speech cut into utterances and recognised.

The sound a card would deliver is espeak-ng speech between stretches of room noise, fed in
0.1 s blocks to the same Segmenter and MicrophoneNode the microphone node runs, then to the
listener's Recogniser; device choice and its errors are checked with a stand-in device list.
"""

import importlib.util
import shutil

import numpy as np
import pytest

from brain.dialogue import parse_colour, parse_yes_no
from erazem_speech.microphone import MicrophoneError, find_input_device
from erazem_speech.recogniser import Recogniser, RecogniserConfig
from erazem_speech.utterances import Segmenter, SegmenterConfig
from erazem_voice.audio import SAMPLE_RATE, mix_at_snr, room_noise, to_int16
from erazem_voice.voices import VoiceSpec, synthesise
from support import REPO_ROOT

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed")
VOICE = VoiceSpec("en-us+f2", 60, 160)


def room_with(sentences, snr_db=20.0, gap_s=1.5, seed=4):
    """One long recording: noise, a sentence, noise, a sentence, ... noise (int16)."""
    rng = np.random.default_rng(seed)
    parts, speech = [], [synthesise(s, VOICE) for s in sentences]
    level = None
    for clean in speech:
        gap = room_noise(int(gap_s * SAMPLE_RATE), rng)
        noise = room_noise(len(clean) + int(gap_s * SAMPLE_RATE), rng)
        mixed = mix_at_snr(clean, noise, snr_db, lead_s=0.0)
        level = level or float(np.std(mixed[len(clean) :]))
        parts += [gap * level, mixed]
    parts.append(room_noise(int(gap_s * SAMPLE_RATE), rng) * level)
    return to_int16(np.concatenate(parts))


def blocks(samples, block_s=0.1):
    n = int(block_s * SAMPLE_RATE)
    return [samples[i : i + n] for i in range(0, len(samples), n)]


@needs_espeak
def test_two_answers_in_a_noisy_room_are_two_utterances_the_listener_understands():
    sound = room_with(["Yes, I will marry him", "I love red"])
    segmenter = Segmenter(SegmenterConfig())
    utterances = [u for b in blocks(sound) for u in segmenter.feed(b)] + segmenter.flush()
    assert len(utterances) == 2
    assert all(1.0 < len(u) / SAMPLE_RATE < 3.5 for u in utterances), [
        len(u) / SAMPLE_RATE for u in utterances
    ]
    recogniser = Recogniser(RecogniserConfig())
    answer = recogniser.recognise(utterances[0], topic="yes_no")
    colour = recogniser.recognise(utterances[1], topic="colour")
    assert parse_yes_no(answer.text) is True, answer
    assert parse_colour(colour.text) == "red", colour


def test_room_noise_alone_is_no_utterance():
    noise = to_int16(room_noise(5 * SAMPLE_RATE, np.random.default_rng(2)) * 300.0)
    segmenter = Segmenter()
    assert [u for b in blocks(noise) for u in segmenter.feed(b)] == [] and not segmenter.in_speech


def test_a_long_sound_is_cut_at_max_s():
    rng = np.random.default_rng(3)
    quiet = room_noise(SAMPLE_RATE, rng) * 10.0
    loud = room_noise(12 * SAMPLE_RATE, rng) * 3000.0
    segmenter = Segmenter(SegmenterConfig(max_s=4.0))
    cut = [u for b in blocks(np.concatenate([quiet, loud])) for u in segmenter.feed(b)]
    assert len(cut) == 3 and all(len(u) / SAMPLE_RATE == pytest.approx(4.0, abs=0.05) for u in cut)


def test_segmenter_settings_out_of_order_are_refused():
    with pytest.raises(ValueError, match="start_db >= end_db"):
        SegmenterConfig(start_db=3.0, end_db=6.0)


class StandInCards:
    """The two calls find_input_device makes of sounddevice, on a fixed device list."""

    def __init__(self, devices, rates=(16000,)):
        self.devices, self.rates = devices, rates

    def query_devices(self):
        return self.devices

    def check_input_settings(self, device, channels, dtype, samplerate):
        if samplerate not in self.rates:
            raise ValueError("Invalid sample rate")


def test_no_input_device_is_a_clear_error():
    cards = StandInCards([{"name": "HDMI out", "max_input_channels": 0, "default_samplerate": 48000}])
    with pytest.raises(MicrophoneError, match="no sound input device"):
        find_input_device(cards, None, SAMPLE_RATE)


def test_an_input_is_found_by_name_and_opened_at_its_own_rate_when_16_khz_is_refused():
    cards = StandInCards(
        [
            {"name": "HDMI out", "max_input_channels": 0, "default_samplerate": 48000},
            {"name": "USB headset", "max_input_channels": 1, "default_samplerate": 48000},
        ],
        rates=(48000,),
    )
    device = find_input_device(cards, "usb", SAMPLE_RATE)
    assert (device.index, device.rate) == (1, 48000)
    with pytest.raises(MicrophoneError, match="no input device 'webcam'; the inputs are 1: USB headset"):
        find_input_device(cards, "webcam", SAMPLE_RATE)


@needs_espeak
def test_the_microphone_node_publishes_each_utterance_at_16_khz():
    import rospy.rostime

    rospy.rostime.set_rostime_initialized(True)
    path = REPO_ROOT / "catkin_ws/src/erazem_speech/nodes/microphone.py"
    spec = importlib.util.spec_from_file_location("microphone_node", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)

    class Publisher:
        messages = []

        def publish(self, msg):
            self.messages.append(msg)

    from erazem_voice.audio import resample

    sound = to_int16(resample(room_with(["Yes, I will marry him"]), SAMPLE_RATE, 48000))
    node = module.MicrophoneNode(Segmenter(SegmenterConfig(), 48000), Publisher(), 48000)
    for block in [sound[i : i + 4800] for i in range(0, len(sound), 4800)]:
        node.on_block(block)
    (audio,) = Publisher.messages
    assert audio.sample_rate == SAMPLE_RATE and 1.0 < len(audio.data) / SAMPLE_RATE < 3.5
    rospy.rostime.set_rostime_initialized(False)
