# Greeter: speaks every sentence on /greeter/say with espeak-ng and logs it.
# Loaded as private parameters (~name) of the greeter node by launch/greeter.launch.

# std_msgs/String sentences to speak (docs/contract.md)
topic: /greeter/say
# where the voice goes: auto (the sound device when ALSA has a playback PCM in /dev/snd, else WAV
# files), device (always play) or wav (always write files)
sink: auto
# folder for the WAV files (one per sentence, NNN_<slug>.wav, numbering continues after the files
# already there); empty: $ROS_HOME/greeter, or <temp dir>/erazem_greeter without ROS_HOME.
# make run passes its run folder here.
output_dir: ""
# the text-to-speech program (looked up on PATH)
binary: espeak-ng
# espeak-ng voice (-v)
voice: en
# words per minute (-s); espeak-ng's default is 175
speed_wpm: 160
# s: longest one sentence may take espeak-ng before it is abandoned with an error
espeak_timeout_s: 20.0
# sentences waiting to be spoken; more are logged but not spoken (with a warning)
queue_size: 20
