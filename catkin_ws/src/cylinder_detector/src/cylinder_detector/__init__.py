"""PCL RANSAC cylinder detection, colour and approach point."""
