"""Lights that leave lighteditor and come back: glTF 2.0 with KHR_lights_punctual, code for the tutorial, and a
self-contained web page drawing the tutorial's shader in WebGL2 (html_export, web_shaders, web/).

Converters only: a scene in, a document out (and back), no GL and no UI, so the command line, the editor and
the tests call the same functions. The conversion's maths lives in `conversion`; what each format keeps is
listed in docs/interop.md.
"""
