# microphone (robot side, erazem_speech): a sound card's input -> utterances on /speech/audio.
# Loaded as private parameters (~name) by launch/microphone.launch (final_task.launch, speech:=microphone).

# erazem_msgs/Audio out, 16 kHz mono int16, one utterance a message (the listener's input)
audio_topic: /speech/audio
# the input device: "" for the system's default, else its index or a part of its name
# (python3 -c "import sounddevice; print(sounddevice.query_devices())" lists them)
device: ""
# s of sound per block from the card
block_s: 0.1
# when sound is speech (erazem_speech.utterances): 20 ms frames against the room's noise floor
segmenter:
  start_db: 12.0            # dB above the noise floor that starts an utterance ...
  start_s: 0.1              # ... held this long
  end_db: 6.0               # dB above the floor below which the utterance may end ...
  end_s: 0.6                # ... after this long (the pause after an answer)
  pad_s: 0.3                # s of sound kept before and after (as the simulator pads its answers)
  max_s: 10.0               # an utterance is cut after this long
  floor_rise_db_per_s: 3.0  # how fast the noise floor follows a louder room (it falls at once)
