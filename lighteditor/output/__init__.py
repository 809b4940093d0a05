"""Output at scale: frame sequences through an overlapped pipeline, video, batches, processes and Ray.

timeline.py and formats.py need no GL; pipeline.py and sequence.py do the frame work on one GL
context; jobs.py and batch.py share presets out over this process, N processes or a Ray cluster.
"""
