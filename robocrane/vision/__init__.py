"""From a camera image to a container (optional extra ``robocrane[vision]``: pyrender, torch, pycocotools)."""
