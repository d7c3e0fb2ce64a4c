"""The robot's speech recognition: pocketsphinx with the domain's language models, and the microphone."""
