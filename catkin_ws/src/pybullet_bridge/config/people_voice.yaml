# people_voice (simulator side, pybullet_bridge; voices from erazem_voice, room noise from pybullet_bridge.speaker): the people's answers as sound.
# Loaded as private parameters (~name) by launch/sim.launch when speech:=audio.

# erazem_msgs/Audio, 16 kHz mono int16, one message per answer
audio_topic: /speech/audio
# dB: active speech level over the room noise's power (sim.launch's speech_snr_db overrides it)
snr_db: 20.0
# s of room noise before and after each answer (a microphone hears the room between words)
pad_s: 0.3
# share of the noise power in a mains hum (50 Hz and harmonics to 250 Hz); the rest is pink noise
hum_share: 0.1
hum_hz: 50.0
# the text-to-speech program (looked up on PATH)
binary: espeak-ng
# folder for one WAV per answer (NNN_<person>_<words>.wav, numbering continues after the files
# there); empty: $ROS_HOME/people_voice; "none": no files. sim.launch passes <speech_dir>/people.
output_dir: ""
# seed of the room noise
seed: 1
# espeak-ng voices per role; a person gets the entry at crc32(id) modulo the list's length.
# variant: -v (en-us + a variant of espeak-ng-data/voices/!v), pitch: -p 0-99, speed_wpm: -s
voices:
  gargamel:
    - {variant: en-us+m3, pitch: 30, speed_wpm: 150}
  woman:
    - {variant: en-us+f2, pitch: 60, speed_wpm: 160}
    - {variant: en-us+f3, pitch: 70, speed_wpm: 165}
    - {variant: en-us+f4, pitch: 55, speed_wpm: 155}
    - {variant: en-us+f1, pitch: 65, speed_wpm: 170}
    - {variant: en-us+f5, pitch: 50, speed_wpm: 160}
  unknown:
    - {variant: en-us, pitch: 50, speed_wpm: 160}
