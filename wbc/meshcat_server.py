"""The viewer's Meshcat server, a subprocess: ``python -m wbc.meshcat_server ADDRESS [meshcat-server args]``.

meshcat 0.3.2's server binds its ZeroMQ socket to 127.0.0.1 but its web server to every
interface (its bridge calls tornado's ``Application.listen(port)`` with no address), so on a
lab network anyone could open the page while a run goes. This runs the same server with the
web server bound to ``ADDRESS`` (127.0.0.1 by default in :class:`~wbc.viewer.MeshcatViewer`;
an explicit address shares it), and prints meshcat's ``zmq_url=`` and ``web_url=`` lines.
"""

from __future__ import annotations

import sys


def main(argv: list[str]) -> None:
    import tornado.web
    from meshcat.servers import zmqserver

    address, rest = argv[0], argv[1:]
    listen = tornado.web.Application.listen

    def bound(self, port, address_=address, **kwargs):
        kwargs.setdefault("address", address_)
        return listen(self, port, **kwargs)

    tornado.web.Application.listen = bound
    sys.argv = [sys.argv[0], *rest]
    zmqserver.main()


if __name__ == "__main__":
    main(sys.argv[1:])
