"""meshcat scenes exported as self-contained static HTML (no server)."""

from toolkit.viewer.export import export_animation, export_view
from toolkit.viewer.scene import SceneBuilder, safe_name
from toolkit.viewer.static_html import render_html, write_html

__all__ = [
    "SceneBuilder",
    "export_animation",
    "export_view",
    "render_html",
    "safe_name",
    "write_html",
]
