"""Robot recordings in and simulated runs out: ROS 2 / ROS 1 bags (``rosbags``), ur_rtde CSV logs,
MCAP export of run directories, and a bag's RGB-D frames for ``evaluate-vision --recorded``.

The readers (``bag``, ``rtde_csv``) turn a recording into :class:`~sdlrun.recordings.streams.Streams`
(numpy arrays named by topic); ``to_log`` turns those into a control log in the base frame;
``importer`` scores it as a hold run (``sdlrun import``); ``export`` and ``bag_writer`` write a run's
trial as MCAP (``sdlrun export``); ``bag_frames`` yields RGB-D frames from a bag.

May import: ``sdlrun.core`` (the transform tree, the metrics' pulse window, oscillation guard),
``sdlrun.control.log``, ``sdlrun.robot`` (FK for /tf), ``sdlrun.vision.recorded`` (the frame type),
``sdlrun.experiment``, ``sdlrun.rundir``; ``importer`` alone also the campaign (it writes a run
directory as ``simulate`` does) and ``sdlrun.tasks.hold`` (the hold's scoring), lazily.
``rosbags`` and ``mcap`` are imported inside functions (the ``ros`` extra).
"""
