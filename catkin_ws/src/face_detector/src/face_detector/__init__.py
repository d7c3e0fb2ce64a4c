"""Face detection (Haar), localisation, approach point and recognition (CNN embedding + SVM)."""
