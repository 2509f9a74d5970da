"""`--foxglove [HOST:PORT]`: where the server listens; only loopback unless a remote address is asked for."""

from __future__ import annotations

import ipaddress

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765  # Foxglove's default connection string (ws://localhost:8765)
DEFAULT_ADDRESS = f"{DEFAULT_HOST}:{DEFAULT_PORT}"
REMOTE_FLAG = "--foxglove-remote"


class AddressError(ValueError):
    """A --foxglove address that cannot be used; the message is the one-line reason."""


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name: it may resolve anywhere


def parse_address(text: str, allow_remote: bool = False) -> tuple[str, int]:
    """'HOST:PORT', ':PORT', 'PORT' or 'HOST' -> (host, port); port 0 = any free port.

    A host that is not loopback (127.0.0.0/8, ::1, localhost) is refused unless `allow_remote`: the
    server takes parameter changes and mission commands from whoever connects, and has no authentication.
    """
    text = text.strip()
    if text.startswith("["):  # [::1]:8765
        host, _, rest = text[1:].partition("]")
        port_text = rest.removeprefix(":")
    elif text.count(":") == 1:
        host, _, port_text = text.partition(":")
    elif text.isdigit():
        host, port_text = "", text
    else:
        host, port_text = text, ""
    host = host or DEFAULT_HOST
    try:
        port = int(port_text) if port_text else DEFAULT_PORT
    except ValueError:
        raise AddressError(f"port must be an integer, got {port_text!r}") from None
    if not 0 <= port <= 65535:
        raise AddressError(f"port must be in [0, 65535], got {port}")
    if not is_loopback(host) and not allow_remote:
        raise AddressError(f"{host} is not a loopback address: the server accepts parameter changes and "
                           f"mission commands from anyone who connects; add {REMOTE_FLAG} to listen beyond "
                           f"this machine")
    return host, port
