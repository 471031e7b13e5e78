"""fastorient.gaze: eye-tracker gaze on the table -> fixations -> reach and grasp (no ROS).

- :mod:`.sample`: one gaze sample on a surface (:class:`~.sample.GazeSample`) and the map of a
  tracker's clock onto the local one;
- :mod:`.pupil`: Pupil Capture's network API client (Pupil Remote ``SUB_PORT``, then the
  ``surface`` topic of the Surface Tracker); :mod:`.pupil_standin`: a server speaking the same API
  (the simulated user's and the tests' Pupil Capture);
- :mod:`.lsl`: a Lab Streaming Layer gaze source (a stream of type ``Gaze`` with x and y);
- :mod:`.surface`: surface coordinates -> a world point on the table, from its four corners;
- :mod:`.marker_surface`: AprilTag markers in a scene camera's image -> image-to-surface
  homography (what Pupil's Surface Tracker does);
- :mod:`.fixation`: I-DT dispersion fixations; :mod:`.blink`: blinks from the confidence;
- :mod:`.reach`: fixation -> the wrist camera above that point, dwell/blinks/button -> grasp;
- :mod:`.user_model`: the simulated gaze user (noise, saccades, blinks, offset, lost samples).
"""
