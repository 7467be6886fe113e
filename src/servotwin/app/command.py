"""`servotwin app [--params FILE | --datasheet FILE] [--port N]`: serve the explorer.

Panel loads only when the command runs, so the rest of the command line starts as fast
as before and works without the `app` extra.
"""

import argparse
import socket

from ..errors import ServotwinError

DEFAULT_PORT = 5006


def add_parser(subs):
    app = subs.add_parser("app", help="the explorer in the browser: a full servo beside its "
                                      "equivalent, live")
    source = app.add_mutually_exclusive_group()
    source.add_argument("--params", metavar="FILE", help="start from this parameter file")
    source.add_argument("--datasheet", metavar="FILE",
                        help="start from the set built from this datasheet (TOML)")
    app.add_argument("--port", type=_port, default=DEFAULT_PORT, metavar="N",
                     help=f"local port of the page (default {DEFAULT_PORT})")
    app.set_defaults(func=cmd_app)


def _port(text):
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed; use a port in 1..65535")
    return value


def cmd_app(args):
    from .explorer import Explorer, read_datasheet, read_params

    if args.params:
        start = read_params(args.params)
    elif args.datasheet:
        start = read_datasheet(args.datasheet)
    else:
        start = None
    Explorer(start)  # refuse a set that cannot run before the server starts
    _check_port(args.port)
    try:
        from .page import serve
    except ImportError as exc:
        raise ServotwinError(f"servotwin app needs Panel ({exc.name} is missing); install "
                             "it with: pip install 'servotwin[app]'") from None
    print(f"servotwin app: open http://localhost:{args.port}/ (Ctrl+C stops it)", flush=True)
    try:
        serve(lambda: Explorer(start), args.port)
    except KeyboardInterrupt:
        pass


def _check_port(port):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError as exc:
            raise ServotwinError(f"--port {port}: cannot listen there ({exc.strerror}); "
                                 "choose another with --port N") from None
