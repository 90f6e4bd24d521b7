"""The core every other part builds on: the entity world, component fields, typed building
from plain data, the clock, plugin checks, camera maths and complete-or-absent output files."""
