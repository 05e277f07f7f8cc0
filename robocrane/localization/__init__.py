"""Localization: sensor-frame observations to crane-base targets (geometry only).

:class:`BasePose` places a crane on the site.
"""

from robocrane.localization.frames import BasePose

__all__ = ["BasePose"]
