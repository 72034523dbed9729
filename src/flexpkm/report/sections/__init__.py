"""Report sections; each module defines ``ORDER``, ``TITLE`` and ``build(ctx)``."""
