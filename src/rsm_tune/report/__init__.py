"""HTML and Markdown reports: ``render_folder(campaign_dir)`` and the comparison report."""
from .render import render, render_folder

__all__ = ["render", "render_folder"]
