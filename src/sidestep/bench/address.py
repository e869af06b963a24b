"""A Dask scheduler's address, checked before anything runs (`sidestep bench --scheduler`)."""

from __future__ import annotations

import re

#: An optional protocol, a host name, IPv4 or [IPv6] address, and a port.
_ADDRESS = re.compile(
    r"(?:(?:tcp|tls|ws|wss|ucx)://)?"
    r"(?:[A-Za-z0-9](?:[A-Za-z0-9.-]*[A-Za-z0-9])?|\[[0-9A-Fa-f:.]+\])"
    r":(?P<port>[0-9]{1,5})"
)


def scheduler_address(text: str) -> str:
    """``text`` without surrounding blanks, if it is an address such as ``tcp://HOST:PORT``.

    Raises:
        ValueError: it is not (empty, no port, a port out of 1-65535, an unknown protocol).
    """
    match = _ADDRESS.fullmatch(text.strip())
    if match is None or not 0 < int(match["port"]) < 65536:
        raise ValueError(f"{text!r} is not a scheduler address such as tcp://HOST:PORT")
    return text.strip()
