"""The finite-state automaton that runs the match-maker task, the greeter and the dialogue."""
