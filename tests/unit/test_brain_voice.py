"""The greeter's voice: espeak-ng commands, the sink choice, WAV files per sentence."""

import shutil
import wave
from pathlib import Path

import pytest

from brain.voice import (
    Voice,
    VoiceConfig,
    VoiceError,
    choose_sink,
    default_output_dir,
    espeak_command,
    sound_device_available,
)
from erazem_voice.files import next_index, slugify, wav_name

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed")


def _duration_and_channels(path: Path) -> tuple[float, int]:
    with wave.open(str(path)) as wav:
        return wav.getnframes() / wav.getframerate(), wav.getnchannels()


@needs_espeak
def test_a_sentence_becomes_a_real_wav_file(tmp_path):
    voice = Voice(VoiceConfig(sink="auto", output_dir=tmp_path), device_available=False)
    assert voice.sink == "wav" and voice.problem() is None
    path = voice.speak("Hello Gargamel, what kind of woman do you like?")
    assert path == tmp_path / "001_hello_gargamel_what_kind_of_woman_do_you.wav"
    duration, channels = _duration_and_channels(path)
    assert channels == 1
    assert duration > 0.3


@needs_espeak
def test_sentences_are_numbered_in_order_and_a_restart_continues(tmp_path):
    voice = Voice(VoiceConfig(sink="wav", output_dir=tmp_path / "run"))
    first = voice.speak("Do you like her?")
    second = voice.speak("-Will you marry Gargamel?")  # a leading '-' must not be read as an option
    assert [first.name, second.name] == ["001_do_you_like_her.wav", "002_will_you_marry_gargamel.wav"]
    assert _duration_and_channels(second)[0] > 0.3
    again = Voice(VoiceConfig(sink="wav", output_dir=tmp_path / "run"))
    assert again.speak("Yes").name == "003_yes.wav"


def test_slug_and_numbering():
    assert slugify("Do you like her? This is her picture.") == "do_you_like_her_this_is_her_picture"
    assert slugify("   ?!  ") == "sentence"
    assert len(slugify("a" * 100)) == 40
    assert slugify("Hello, what is your favourite colour?", max_length=12) == "hello_what_i"
    assert wav_name(7, "Hi!") == "007_hi.wav"
    assert wav_name(1234, "x") == "1234_x.wav"
    with pytest.raises(ValueError):
        wav_name(0, "x")


def test_next_index_skips_files_already_there(tmp_path):
    assert next_index(tmp_path / "missing") == 1
    for name in ("001_a.wav", "012_b.wav", "notes.txt", "7_short.wav"):
        (tmp_path / name).touch()
    assert next_index(tmp_path) == 13


def test_espeak_command():
    assert espeak_command("Hi", Path("/tmp/x.wav"), voice="en-gb", speed_wpm=150) == [
        "espeak-ng",
        "-v",
        "en-gb",
        "-s",
        "150",
        "-w",
        "/tmp/x.wav",
        "--",
        "Hi",
    ]
    assert espeak_command("Hi") == ["espeak-ng", "-v", "en", "-s", "160", "--", "Hi"]


def test_sink_choice(tmp_path):
    assert choose_sink("auto", True) == "device"
    assert choose_sink("auto", False) == "wav"
    assert choose_sink("wav", True) == "wav"
    assert choose_sink("device", False) == "device"
    with pytest.raises(ValueError, match="sink must be one of"):
        choose_sink("speaker", True)
    assert not sound_device_available(tmp_path / "nosnd")
    (tmp_path / "controlC0").touch()
    (tmp_path / "pcmC0D0c").touch()  # a capture device only
    assert not sound_device_available(tmp_path)
    (tmp_path / "pcmC0D0p").touch()
    assert sound_device_available(tmp_path)


def test_default_output_dir():
    assert default_output_dir({"ROS_HOME": "/data/ros"}) == Path("/data/ros/greeter")
    assert default_output_dir({}).name == "erazem_greeter"


def test_missing_binary_gives_one_clear_error(tmp_path):
    voice = Voice(VoiceConfig(sink="wav", output_dir=tmp_path, binary="espeak-ng-not-installed"))
    problem = voice.problem()
    assert problem is not None and "espeak-ng-not-installed" in problem and "not found" in problem
    with pytest.raises(VoiceError, match="not found on PATH"):
        voice.speak("Hello")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("binary", "message"), [("false", "false exited 1"), ("true", "true wrote no audio to")]
)
def test_a_failing_or_silent_synthesiser_is_reported(tmp_path, binary, message):
    """espeak-ng exits 0 even when it cannot write the file: the file itself is checked too."""
    voice = Voice(VoiceConfig(sink="wav", output_dir=tmp_path, binary=binary))
    with pytest.raises(VoiceError, match=message):
        voice.speak("Hello")


def test_the_greeters_parameters_make_its_voice_with_the_default_folder_when_none_is_set(tmp_path):
    from brain.voice import GreeterConfig

    voice = GreeterConfig(voice="en-us", speed_wpm=140, espeak_timeout_s=5.0).voice_config(tmp_path)
    assert (voice.output_dir, voice.voice, voice.speed_wpm, voice.timeout_s) == (tmp_path, "en-us", 140, 5.0)
    assert GreeterConfig(output_dir=" ~/speech ").voice_config(tmp_path).output_dir.name == "speech"
