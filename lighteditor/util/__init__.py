"""Utilities below every other layer: atomic files, images, config folders, errors, interrupts, the
background worker, where the data folders are."""
