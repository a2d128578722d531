"""Headless Chromium for the browser tests: screenshots and the DOM after virtual time."""

from __future__ import annotations

import shutil
import socket
import subprocess
import tempfile
import threading
from pathlib import Path

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--mute-audio",
    # Chromium's optimisation-guide service (hints and models from
    # optimizationguide-pa.googleapis.com) is the browser's, not the page's: off.
    "--disable-features=OptimizationGuideModelDownloading,OptimizationHintsFetching,"
    "OptimizationTargetPrediction,OptimizationHints",
]


def chromium() -> str:
    """The Chromium binary; `make browser` installs Debian's package when it is missing."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    raise RuntimeError("no chromium on PATH: run `make browser` (Debian package chromium)")


#: Hosts Chromium itself contacts on start (seen with a blank page), and its optimisation
#: guide, which Chromium 156 contacted a few seconds into some runs on a busy machine (the
#: flags above turn it off; it stays listed for builds that ignore them).
BROWSER_HOSTS = (
    "update.googleapis.com",
    "accounts.google.com",
    "clients2.google.com",
    "optimizationguide-pa.googleapis.com",
)


class ProxyTrap:
    """A local proxy that only records request lines: any network request the page makes
    reaches it (Chromium is told to send everything, loopback included, through it).

    Each connection is read until its request line ends or the client closes it. Chromium
    opens connections to its proxy ahead of need and, when it exits first (on a busy
    machine), closes them without sending a byte: those carry no request and are only
    counted. :meth:`close`, called after Chromium has exited, also takes the connections
    still waiting to be accepted and waits for every reader.
    """

    #: Longest wait for a connection's request line [s] (Chromium has exited by then).
    READ_TIMEOUT = 30.0

    def __init__(self) -> None:
        self.server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.server.bind(("127.0.0.1", 0))
        self.server.listen(16)
        self.server.settimeout(0.2)
        self.port = self.server.getsockname()[1]
        self.connections = 0
        self.requests: list[str] = []
        self._lock = threading.Lock()
        self._readers: list[threading.Thread] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                connection, _ = self.server.accept()
            except OSError:
                continue
            self._start_reader(connection)

    def _start_reader(self, connection: socket.socket) -> None:
        reader = threading.Thread(target=self._read, args=(connection,), daemon=True)
        self._readers.append(reader)
        reader.start()

    def _read(self, connection: socket.socket) -> None:
        data = b""
        connection.settimeout(self.READ_TIMEOUT)
        try:
            while b"\r\n" not in data:
                chunk = connection.recv(512)
                if not chunk:
                    break
                data += chunk
        except OSError:
            data += b"?"  # no line and no close: an unknown request, reported as one
        finally:
            connection.close()
        with self._lock:
            self.connections += 1
            if data:
                self.requests.append(data.split(b"\r\n", 1)[0].decode("latin-1"))

    def page_requests(self) -> list[str]:
        """Requests that are not Chromium's own services (updates, time, accounts).

        Chromium contacts these hosts with any page, a blank one included, whatever the
        flags; they are the browser's requests, not the page's.
        """
        return [r for r in self.requests if not any(host in r for host in BROWSER_HOSTS)]

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.server.setblocking(False)
        while True:
            try:
                connection, _ = self.server.accept()
            except OSError:
                break
            connection.setblocking(True)
            self._start_reader(connection)
        for reader in self._readers:
            reader.join(timeout=2 * self.READ_TIMEOUT)
        self.server.close()


def run_page(
    page: Path,
    budget_ms: int,
    screenshot: Path | None = None,
    dump_dom: bool = False,
    proxy_port: int | None = None,
    size: tuple[int, int] = (800, 600),
    fragment: str = "",
) -> str:
    """Load ``page`` (with ``#fragment`` when given) with a virtual-time budget; return the
    DOM when ``dump_dom``."""
    with tempfile.TemporaryDirectory() as profile:
        command = [
            chromium(),
            *FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={size[0]},{size[1]}",
            f"--virtual-time-budget={budget_ms}",
        ]
        if proxy_port is not None:
            command += [
                f"--proxy-server=http://127.0.0.1:{proxy_port}",
                "--proxy-bypass-list=<-loopback>",
            ]
        if screenshot is not None:
            command.append(f"--screenshot={screenshot}")
        if dump_dom:
            command.append("--dump-dom")
        command.append(page.resolve().as_uri() + (f"#{fragment}" if fragment else ""))
        result = subprocess.run(command, capture_output=True, text=True, timeout=120)
        if result.returncode != 0:
            raise RuntimeError(f"chromium failed ({result.returncode}): {result.stderr[-500:]}")
        return result.stdout
