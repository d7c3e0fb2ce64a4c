# Colour classifier of both detectors and its training (make models-colours: bench/colour_samples.py).

classifier:
  # Method and colour space the detectors use: bench/bench_colours.py compares
  # knn (k = 3/5/7), decision_tree, random_forest, naive_bayes and linear_svm in
  # rgb, hsv and lab on held-out ring and cylinder samples (bench/results/colours.json).
  # Under the training worlds' light every combination scores 1.000; on the same
  # held-out worlds under darker light than any training view, naive Bayes in HSV
  # keeps 0.986 / 1.000 for rings and wells (Lab 1.000 / 1.000; on six fresh worlds
  # both 0.991), while kNN in RGB (the student system's choice) falls to 0.91 / 0.77:
  # dimmed colours drift towards black in RGB distance, but keep their hue. So:
  # naive Bayes in HSV, the hue scaled by chroma (erazem_colour.features).
  method: naive_bayes
  space: hsv
  # Neighbours for knn (ignored by the other methods).
  k: 5
  # Naive Bayes: least standard deviation of a class's feature (features span about 0..1). The
  # rendered greys have exactly zero chroma; without a floor a grey mean tinted by 3 RGB units
  # was yellow (gen_1049: the white ring trusted as yellow).
  min_feature_sd: 0.03

generation:
  # Generated worlds (erazem_world.generator seeds) rendered for training and
  # for the held-out test set; the default world is in neither, so the
  # integration tests on it see colours the classifier was not trained on.
  train_world_seeds: [1, 2, 3, 4, 5, 6]
  heldout_world_seeds: [21, 22, 23]
  # Seed of the viewpoint and lighting draws.
  seed: 0
  # Views drawn per ring or well (tries at most view_attempts poses).
  views_per_object: 6
  view_attempts: 200
  # Viewing distance ranges (m): rings are out of the camera's view nearer than
  # about 1.2 m (they float 0.45 m above the optical centre).
  ring_distance_m: [1.2, 2.5]
  cylinder_distance_m: [0.8, 2.5]
  # Rings are seen at most this far off their hole axis (deg); heading jitter (deg).
  max_view_angle_deg: 55.0
  yaw_jitter_deg: 12.0
  # Room a viewpoint needs around it (the robot's radius, m).
  robot_radius_m: 0.2
  # A pixel belongs to the object when its noise-free 3-D point lies this close to its surface (m).
  mask_tolerance_m: 0.006
  # Fewest object pixels for a sample (occluded views are skipped).
  min_pixels: 30
  lighting:
    # Brightness multiplier far from every lamp, drawn per view.
    ambient_gain: [0.55, 1.0]
    # Lamps per view, where, how bright and how wide (Gaussian radius).
    lamps: 3
    lamp_x_m: [-3.5, 3.5]
    lamp_y_m: [-3.0, 3.0]
    lamp_gain: [0.0, 0.45]
    lamp_radius_m: [1.0, 2.5]
    # Elevation of the renderer's light (deg); its azimuth is uniform.
    light_elevation_deg: [30.0, 80.0]
