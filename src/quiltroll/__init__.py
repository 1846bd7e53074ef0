"""quiltroll: virtual prototype of solar-greenhouse insulation-quilt rolling machines on MuJoCo."""

__version__ = "0.1.0"
