# fastorient_node's frame accounting since it started, published on ~statistics (about 1 Hz).
# received = processed + dropped_stale + dropped_future + rejected; superseded frames never
# reached the node's callback (rospy's queue_size=1 kept only the newest), they are counted from
# header.seq gaps.
std_msgs/Header header        # stamp: when these counts were taken
uint64 received               # image_raw messages that reached the callback
uint64 processed              # frames given to FastOrient (each produced an orientation message)
uint64 found                  # processed frames in which the target was found
uint64 dropped_stale          # frames older than ~max_age when they arrived (not processed)
uint64 dropped_future         # frames stamped more than ~max_future ahead of the node's clock (not processed)
uint64 rejected               # malformed or unsupported images (each answered with found=false)
uint64 superseded             # frames skipped because a newer one arrived first (seq gaps)
uint64 debug_images           # debug_image messages published (only while someone subscribes)
float64 detect_time_mean      # [s] FastOrient.detect per frame, mean over the last period
float64 detect_time_max       # [s] the same, maximum
float64 age_mean              # [s] frame age (now - header.stamp) at the callback, last period
