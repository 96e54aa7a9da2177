"""``btnav run MISSION --serve [HOST:]PORT``: the view of a running mission, wired to the runner through
``run_mission``'s ``on_tick`` and ``should_stop``."""

from __future__ import annotations

from btnav.formats.mission import Mission
from btnav.runner.loop import TickView
from btnav.runner.report import RunResult
from btnav.tools.view.hub import Hub
from btnav.tools.view.server import ViewServer, parse_address

STOP_REASON = "stopped from the viewer"


class LiveView:
    """Serves the page of one run from :meth:`start` until :meth:`finish`."""

    def __init__(self, mission: Mission, address: str) -> None:
        host, port = parse_address(address)
        self.hub = Hub(mission)
        self.server = ViewServer(self.hub, host, port)

    def start(self) -> LiveView:
        """Serve, and print the page's address on stderr."""
        self.server.start().announce()
        return self

    def on_tick(self, view: TickView) -> None:
        self.hub.on_tick(view)

    def should_stop(self) -> str | None:
        """The runner asks once a tick: the reason to stop once a viewer pressed Stop."""
        return STOP_REASON if self.hub.stop_requested else None

    def finish(self, result: RunResult | None) -> None:
        """Show the end (status, reason, report), let open pages receive it, and close the server."""
        try:
            self.hub.finish(result.as_json() if result is not None else None)
            self.server.drain()
        finally:
            self.server.close()
