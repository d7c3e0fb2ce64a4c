# Sound as a microphone delivers it: mono, 16-bit signed PCM (docs/contract.md).
# Debian 12 packages no audio_common_msgs, hence this message. The simulator's people_voice node
# (erazem_speech) sends one message per utterance: the speech with room noise before and after.
# The speaker is not named: the robot knows only what it hears.
Header header       # stamp: sim time the sound starts; frame_id: the microphone ("microphone")
uint32 sample_rate  # Hz; the listener expects 16000
int16[] data        # the samples, -32768..32767
