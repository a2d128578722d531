"""meshcat scenes exported as self-contained static HTML (no server), or shown inline."""

from toolkit.viewer.export import animation_commands, export_animation, export_view, view_commands
from toolkit.viewer.inline import InlineView, show
from toolkit.viewer.scene import SceneBuilder, safe_name
from toolkit.viewer.static_html import render_html, write_html

__all__ = [
    "InlineView",
    "SceneBuilder",
    "animation_commands",
    "export_animation",
    "export_view",
    "render_html",
    "safe_name",
    "show",
    "view_commands",
    "write_html",
]
