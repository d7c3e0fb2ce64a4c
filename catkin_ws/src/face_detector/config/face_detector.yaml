# Parameters of the face_detector node (private namespace; loaded by launch/perception.launch
# and launch/face_detector.launch). Units: metres, seconds, pixels.

# --- topics and frames
rgb_topic: /camera/rgb/image_raw            # sensor_msgs/Image rgb8
depth_topic: /camera/depth/image_raw        # sensor_msgs/Image 32FC1, metres, NaN = no return
camera_info_topic: /camera/rgb/camera_info  # intrinsics of the rgb image (depth is registered to it)
map_topic: /map                             # latched nav_msgs/OccupancyGrid for the approach point
output_topic: /face_detections_raw          # erazem_msgs/ObjectDetection, one per face per frame
target_frame: map                           # poses are published in this frame
tf_timeout: 0.2                             # seconds to wait for the camera pose at the image stamp

# --- synchronisation of rgb + depth + camera_info (message_filters)
sync: exact            # exact (TimeSynchronizer, same stamps) or approximate (ApproximateTimeSynchronizer)
sync_queue_size: 10    # messages kept per topic while waiting for partners
sync_slop: 0.05        # approximate only: largest stamp difference (s) in one set

# --- Haar cascade (cv2.data.haarcascades/haarcascade_frontalface_default.xml)
haar_scale_factor: 1.1     # image pyramid step; larger is faster but misses more
haar_min_neighbours: 3     # overlapping raw hits needed for a detection
haar_min_size: 20          # smallest face box edge (px, full resolution): ~2.5 m away for a 0.25 m picture
haar_max_size: 0           # largest face box edge (px); 0 = no limit
haar_downscale: 1.0        # detect on the image resized by this factor (1 = full 640 x 480)
haar_min_image_width: 400  # enlarge narrower images to this width first: the cascade's window is 24 px, and
                           # at 320 x 240 a face 2.3 m off is 20-26 px (found in 5 of 29 frames, 25 at 400)
haar_equalise: false       # histogram-equalise the grey image before detecting

# --- localisation
depth_centre_fraction: 0.5     # the central part of the box (fraction of its edge) whose depths are used
min_valid_depth_fraction: 0.3  # at least this share of those depths must be valid (finite, in range)
max_distance: 3.5              # faces farther than this (planar depth) are ignored: too few pixels
min_height: 0.1                # m, map z of the box centre: pictures hang on the walls below their tops
max_height: 0.5                # (centre 0.35 m on 0.6 m walls); a box centred higher is the wall's top edge
                               # with what shows above it (gen_1039: a red ring over a wall, trusted as a face)

# --- wall anchoring and approach point (erazem_geometry.walls)
approach_distance: 0.6      # approach point this far out from the wall surface, along the wall normal
wall_search_radius: 0.6     # BFS radius from the face to the nearest wall cell
wall_patch_radius: 0.75     # half-size of the map patch the Hough transform runs on
image_padding: 0.25         # the published face image extends the Haar box by this fraction each side

# --- recognition
# world: set by the launch file (name under worlds/ or a path); its face gallery trains the SVM.
recogniser: auto      # auto: hybrid when a gallery face is a photograph, else cnn; hybrid: CNN + dlib's descriptor; cnn: the CNN alone (both: nearest gallery view, README faces)
model_path: ""        # CNN weights (an ensemble of two networks); "" = the package's models/face_embedding.pt
svm_cache_dir: ""     # where face_svm_<gallery key>.pkl (SVM or gallery views) lives; "" = $ERAZEM_ROOT/.ros, else $ROS_HOME, else ~/.ros
torch_threads: 1      # CPU threads for the embedding network

# --- throttled embedding (hybrid only: dlib costs 40-900 ms a crop here, so it runs in a worker
# process on the largest crop (nearest view) of each tracked face; the other detections go out as `unknown`)
embed_period: 0.3     # s: at most one embedding per tracked face this often
track_radius: 0.5     # m: a face this close (in map) to a track is that track's (the robustifier's min_distance)
track_timeout: 2.0    # s: a track not seen this long is forgotten and its held crop published unlabelled

# --- view gate (erazem_geometry.views): skip frames whose view barely changed since the last one
# processed (standing still, creeping); all zero processes every frame. Driving at 0.3 m/s about every
# other frame passes, turning on the spot every frame, standing still one a second. The shutdown log
# line says how many frames were processed.
view_gate:
  min_translation: 0.05  # m the camera moved since the last processed frame
  min_rotation: 0.05     # rad it turned since then
  max_period: 1.0        # s after which a frame is processed anyway
