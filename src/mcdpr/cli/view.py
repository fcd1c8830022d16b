"""`mcdpr view ROBOT`: the interactive workspace explorer in the browser (`mcdpr.viewer`)."""

from __future__ import annotations

import sys

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def cmd_view(args) -> int:
    from mcdpr.errors import McdprError

    try:
        from mcdpr.viewer.server import serve
    except ImportError as error:
        raise McdprError(f"mcdpr view needs the extra 'view': pip install 'mcdpr[view]' ({error})") from None
    from mcdpr.viewer.state import ViewerState

    # Read and validate once: a bad robot file stops here, before anything listens. Each page
    # (connection) then edits its own copy.
    loaded = ViewerState.from_file(args.robot)
    if args.host not in LOOPBACK:
        print(
            f"mcdpr: warning: --host {args.host}: the viewer is reachable from other machines; "
            "anyone who can reach this port can use it (it has no login)",
            file=sys.stderr,
        )

    def ready(url):
        print(f"mcdpr view: {args.robot} at {url} (Ctrl-C stops the server)", flush=True)
        if not args.no_browser:
            import webbrowser

            webbrowser.open(url)

    serve(lambda: ViewerState(loaded.data, name=loaded.name), host=args.host, port=args.port, ready=ready)
    return 0


def _port(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be between 0 and 65535, got {value}")
    return value


def register(sub) -> None:
    """Add ``view`` to the subparsers ``sub``."""
    p = sub.add_parser("view", help="interactive workspace explorer in the browser (needs mcdpr[view])")
    p.add_argument("robot", help="robot file (YAML or JSON)")
    p.add_argument("--port", type=_port, default=8050, help="port to listen on (default 8050; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1, this machine only)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser; just print the URL")
    p.set_defaults(run=cmd_view)
