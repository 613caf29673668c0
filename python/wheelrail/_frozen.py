"""The ``replace()`` of the package's frozen parameter dataclasses (:class:`wheelrail.Wheel`,
:class:`wheelrail.Contact`)."""

from __future__ import annotations

import dataclasses
from typing import Any, cast


class Replace:
    def replace(self, **changes) -> Any:
        """Return a copy with the named fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(cast(Any, self), **changes)
