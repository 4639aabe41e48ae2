"""Built-in materials, one module each, with their sources.

``MATERIALS`` maps the names a scene may give (``chain.material``) to a
:class:`~.base.Material`; a scene's ``[material]`` section overrides any
constant (:func:`taperchain.model.scene.material_of`).
"""
from .base import JohnsonCook, Material, MieGruneisen
from .copper import COPPER
from .sic import SIC
from .steel4340 import STEEL_4340
from .ti6al4v import TI6AL4V

MATERIALS: dict[str, Material] = {m.name: m for m in (SIC, TI6AL4V, COPPER, STEEL_4340)}

__all__ = ["JohnsonCook", "MATERIALS", "Material", "MieGruneisen"]
