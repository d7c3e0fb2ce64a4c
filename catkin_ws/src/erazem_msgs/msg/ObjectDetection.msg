# One detection of an object of interest (raw from a detector, or a trusted
# object from a robustifier). Poses are in the `map` frame.
Header header
# unique id: per detection for raw messages, per object for robustified ones
string id
# picture of the object (the face crop for faces)
sensor_msgs/Image image
# where the object is
geometry_msgs/Pose object_pose
# where the robot should stand (and look) to approach it
geometry_msgs/Pose approaching_point_pose
# colour label: black, white, red, green, blue, yellow (empty for faces)
string color
# recognised person id from the world's face gallery, or "unknown" (faces only)
string face_label
# face, ring or cylinder
string type
# data of a barcode/QR code on the object, if any
string barcode_data
# number of raw detections merged into this object (1 for a raw detection)
uint32 detection_count
