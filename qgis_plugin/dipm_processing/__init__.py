"""QGIS plugin: the landlab-dipm Processing provider (``dipm:`` algorithms)."""


def classFactory(iface):  # noqa: N802 - the name QGIS looks for
    """The plugin object QGIS asks for when it loads the plugin."""
    from .plugin import DipmPlugin

    return DipmPlugin(iface)
