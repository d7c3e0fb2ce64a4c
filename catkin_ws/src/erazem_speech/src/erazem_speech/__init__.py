"""Speech as sound: the simulated people's voices (espeak-ng + room noise) and the robot's listener."""
