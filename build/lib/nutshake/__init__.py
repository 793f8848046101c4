"""nutshake: reproducible DEM studies of the Brazil-nut effect in vibrated granular beds.

One config file (``config/params.yaml``) becomes LIGGGHTS decks rendered from Jinja templates,
run by a Snakemake pipeline (pack -> relax -> shake -> post -> plot).
"""
__version__ = "0.1.0"
