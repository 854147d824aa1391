"""The AUVs' cameras: MuJoCo's OpenGL renderer or the ray-cast camera (docs/CAMERA.md)."""

from auv_torchrl.sim.camera.raycast import RaycastCamera
from auv_torchrl.sim.camera.render import CameraSet

__all__ = ["CameraSet", "RaycastCamera"]
