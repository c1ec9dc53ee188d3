"""The installed distribution's version, for the package, the command line and the manifests."""

from importlib.metadata import PackageNotFoundError, version

__all__ = ["__version__"]

try:
    __version__ = version("rapidmove")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"
