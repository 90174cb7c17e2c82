"""Robot recordings in and simulated runs out: ROS 2 / ROS 1 bags (``rosbags``), ur_rtde CSV logs,
MCAP export of run directories, and a bag's RGB-D frames for ``evaluate-vision --recorded``.

The readers (``bag``, ``rtde_csv``) turn a recording into :class:`~sdlrun.recordings.streams.Streams`
(numpy arrays named by topic); ``to_log`` turns those into a control log in the base frame, through
the transform tree (:mod:`.tf_tree`); ``importer`` scores it as a hold run (``sdlrun import``);
``export`` and ``bag_writer`` write a run's trial as MCAP (``sdlrun export``); ``bag_frames`` yields
RGB-D frames from a bag.

May import: ``sdlrun.core``, ``sdlrun.control.log``, ``sdlrun.robot`` (FK for /tf),
``sdlrun.vision.recorded`` (the frame type), ``sdlrun.experiment``, ``sdlrun.rundir`` (the run
format, both ways), ``sdlrun.tasks`` (the hold's scoring, the camera mount, seeds).
``rosbags`` and ``mcap`` are imported inside functions (the ``ros`` extra).
Never: ``sdlrun.campaign``, ``sdlrun.reporting``, ``sdlrun.sim.bullet``, ``sdlrun.sim.mujoco``.
"""
