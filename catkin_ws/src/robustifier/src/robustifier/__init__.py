"""Clusters raw detections into trusted objects with robust position and approach-point estimates."""
