"""Jobs on a Dask cluster: chunks of a movement table computed by workers, each written as one
Parquet part of a partitioned table (``part-00000.parquet``, ... and ``_manifest.json``).

dask.distributed is optional (``pip install "rapidmove[distributed]"``) and imported only by
:mod:`.cluster` and :mod:`.run` when a cluster is used; :mod:`.chunks` needs pyarrow only.
"""

from .chunks import MANIFEST, ChunkPlan, read_manifest
from .cluster import INSTALL, open_client, parse_cluster
from .run import ClusterError, combine_parts, run_parts, run_tables

__all__ = ["ChunkPlan", "MANIFEST", "read_manifest", "INSTALL", "open_client", "parse_cluster",
           "ClusterError", "run_parts", "run_tables", "combine_parts"]
