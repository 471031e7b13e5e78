"""The folder a rostest run makes in /tmp, removed at the end unless the .test says keep:=true.

Imported by the checkers of the .test files whose ``dir`` arg is ``/tmp/$(anon ...)``. The .test
passes ``<param name="remove_dir" value="$(arg dir)" unless="$(arg keep)"/>`` to its checker,
whose TestCase also derives from :class:`RemovesTestFolder`: at the end (tearDownClass, once the
checker's tests are over, passed or not) it removes only what the test made there -- the images
make_scenes wrote (the global ``scenes`` parameter, its JSON, names them and their folder) and
the entries of the class's ``made`` (e.g. a node's ROS_HOME) -- and then the folders that this
leaves empty. Anything else found there stays, and so does the folder then.

Two things the .test must respect:

- rostest starts the nodes again for each of its <test>s, in test-name order, and camera_node
  reads its image folder when it starts: in a .test with several <test>s, only the checker that
  runs last (the last test-name in sort order) may be given ``remove_dir``;
- the nodes run on after the cleanup, until rostest stops them: camera_node decodes every image
  once, at start-up, and plays them from memory, so removing the files does not disturb it.
"""
import json
import os
import shutil

import rospy


def _inside(path, folder):
    return os.path.commonpath([path, folder]) == folder


def remove_test_folder(folder, made=(), scenes=None):
    """Remove from ``folder`` what a test made there, then ``folder`` if that leaves it empty.

    Args:
        folder: the test's folder (the .test's ``$(arg dir)``).
        made: entries of ``folder`` (names or relative paths) that the test's nodes write: each
            is removed, a folder with all it holds.
        scenes: make_scenes' output (the decoded JSON) or None: its ``frames``' files are
            removed from its ``dir``, and that folder too when it is inside ``folder`` and
            ends empty. Ignored when its ``dir`` is not ``folder`` or inside it.

    Returns:
        The names left in ``folder`` (empty when it is gone).
    """
    folder = os.path.abspath(folder)
    if scenes:
        scene_dir = os.path.abspath(scenes["dir"])
        if _inside(scene_dir, folder):
            for frame in scenes["frames"]:
                try:
                    os.remove(os.path.join(scene_dir, frame["file"]))
                except FileNotFoundError:
                    pass
            if scene_dir != folder:
                try:
                    os.rmdir(scene_dir)
                except OSError:  # not empty (or gone): leave it
                    pass
    for name in made:
        path = os.path.join(folder, name)
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        elif os.path.lexists(path):
            os.remove(path)
    try:
        os.rmdir(folder)
    except FileNotFoundError:
        return []
    except OSError:  # not empty: leave it, with whatever else is there
        return sorted(os.listdir(folder))
    return []


class RemovesTestFolder:
    """Mix-in of a checker's TestCase: ``~remove_dir``, when given, is cleaned at the end.

    ``made`` lists what the test's nodes write in the folder besides make_scenes' images.
    """

    made = ()

    @classmethod
    def tearDownClass(cls):
        folder = rospy.get_param("~remove_dir", "")
        if folder:
            left = remove_test_folder(folder, cls.made, json.loads(rospy.get_param("scenes", "null")))
            if left:
                rospy.loginfo("%s left in place: it also holds %s", folder, ", ".join(left))
        super().tearDownClass()
