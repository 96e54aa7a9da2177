"""The live web view: ``btnav run MISSION --serve`` and ``btnav view TRACE``.

The tick loop hands a cheap :class:`~btnav.tools.view.capture.Capture` to a :class:`~btnav.tools.view.hub.Hub`
only when a viewer is waiting for one; the HTTP threads turn it into the snapshot JSON and stream it.
A recorded trace is stepped through once into a :class:`~btnav.tools.view.recording.Recording`, from which
any tick's snapshot is rebuilt for the timeline.
"""
