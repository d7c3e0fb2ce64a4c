"""Pure library: colour classifier (six labels) shared by the ring and cylinder detectors, and its training."""
