# fastorient_node's private parameters with their defaults (load with <rosparam file=...>
# inside the node, as fastorient.launch does). Every fastorient.Params field has the same name
# here; all of them can also be changed at run time:
#   rosrun rqt_reconfigure rqt_reconfigure     or
#   rosrun dynamic_reconfigure dynparam set /fastorient mode paper
# Uncomment a line to change it.

# --- fastorient.Params (see src/fastorient/vision/params.py for each rule) ---
# mode: improved               # improved | paper (the paper's pipeline as published)
# n_frames: 15                 # frames per estimate: the estimate service's default (paper: 15)
# dark_count_fraction: 0.3255  # the paper's dark-pixel rule, 100,000 of 307,200 pixels
# black_range: [0, 0]          # channel ranges: a YAML list or a "low, high" string
# dark_gray_range: [95, 125]
# paint_black_range: [0, 45]
# paint_gray_range: [95, 170]
# white_range: [200, 255]
# paint_colour: [77, 153, 77]  # RGB grayscale pixels are painted with (paper)
# otsu_polarity: above        # above | minority: which side of each Otsu threshold is the object
# min_area_fraction: 0.004883  # smallest region: 1,500 of 307,200 pixels (paper)
# max_area_fraction: 0.5       # larger regions are background (improved mode)
# open_kernel: 5               # [px at 640x480] opening kernel diameter, 0 = skip
# close_kernel: 7              # [px at 640x480] closing kernel diameter, 0 = skip
# round_elongation: 1.3        # major/minor ratio below which the object is round
# work_scale: 0                # processing scale; 0 = the mode's default (paper 1.0, improved 0.5)
# border_fraction: 0.05        # improved mode: border band used for the background model
# bg_clusters: 3
# bg_min_cluster_fraction: 0.08
# shadow_ratio: 0.5
# highlight_ratio: 1.12
# chroma_tolerance: 14.0
# border_percentile: 98.0
# border_margin: 1.3
# learned_cue: true            # improved mode: the learned pixel cue's second opinion
# learned_target: true         # improved mode: a doubtful colour target, or none, goes to the learned target's network (false: the per-pixel model's rules)

# --- the node ---
# max_age: 0.5                 # [s] frames older than this on arrival are dropped (counted)
# max_future: 0.1              # [s] frames stamped further ahead of the node's clock are dropped (counted; start-up only)
# max_pixels: 8294400          # larger images (width * height) are rejected; 3840x2160
# estimate_timeout: 5.0        # [s] the estimate service's timeout when the request says 0
# buff_size: 16777216          # [bytes] subscriber receive buffer (start-up only)
# image_transport: raw        # raw: image_raw; compressed: image_raw/compressed, JPEG or PNG (start-up only)
# statistics_period: 1.0       # [s] ~statistics publishing period (start-up only)
