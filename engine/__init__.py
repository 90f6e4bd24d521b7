"""engine: an entity-component framework for character animation and physics.

The packages split the way the seed's modules do: System (`engine.system`), ObjectManager
(`engine.objects`), Graphics (`engine.graphics`), animation and physics. Importing
`engine` is cheap on purpose: heavy modules (numpy, pyglet) load only when used.
"""

__version__ = "0.1.0"
