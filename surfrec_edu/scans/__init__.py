"""From scans to models (chapters 10-14).

``range_images`` and ``scanner`` (range images, read and simulated), ``icp``
(registration), ``zipper`` (Turk-Levoy zippering), ``vrip`` (Curless-Levoy
volumetric merging) and ``marching_cubes`` (the surface of a volume).
"""
