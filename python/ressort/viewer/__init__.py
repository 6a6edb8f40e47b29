"""``ressort view``: a three.js page (bundled in ``dist/`` at build time, no network needed) served locally
with the bake behind a small API. See docs/viewer.md."""

from ressort.viewer.server import DIST, ViewerError, ViewerServer, bundle_dir, view

__all__ = ["DIST", "ViewerError", "ViewerServer", "bundle_dir", "view"]
