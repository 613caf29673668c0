"""The ``replace()`` of the package's frozen parameter dataclasses (:class:`wheelrail.Wheel`,
:class:`wheelrail.Contact`)."""

from __future__ import annotations

import dataclasses


class Replace:
    def replace(self, **changes):
        """Return a copy with the named fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)
