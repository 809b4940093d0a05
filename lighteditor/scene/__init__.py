"""The scene and its file format: the data (no GL, no UI), colours, attenuation, presets (JSON) and generated scenes."""
