"""Transport (`vglb/Transport-v0`, supplement F): move an ingredient from the robot's left to a
plate on its right.

A config's ingredient (vglb.objects.ingredients) is a rigid food, or a container holding a
portion of grains (granular) or of free-flowing beads (our stand-in for a sauce). The env's
object is what the hand takes: the food, or the container. The plate is fixed to the table at
catalogue.TRANSPORT_PLATE; a config's goal is its well's centre.

Success, judged on the last state:
- rigid: the food rests on the plate (its centre over the plate, its lowest point no higher than
  ON_PLATE_HEIGHT above the plate's base) and no finger touches it;
- granular and free-flowing: at least TRANSFERRED of the portion's mass lies on the plate (a
  particle's centre over the plate and below its rim plus one diameter) and the container is
  still in the hand. `info["transferred"]` keeps that fraction (the soft label).

The particles are set on a lattice inside the container (ingredients.portion_lattice) at every
reset and settle with it (the scene is at rest before the episode starts).
"""
from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial import ConvexHull

from vglb.errors import VglbError
from vglb.objects import ingredients
from vglb.objects.catalogue import TRANSPORT_PLATE, Config
from vglb.sim import scene
from vglb.tasks.tabletop import MAX_OBJECT_SPEED, TableTopEnv

TRANSFERRED = 0.8
ON_PLATE_HEIGHT = ingredients.PLATE_RIM + 0.01  # m above the plate's base: resting on it, not held over it
PARTICLE_REST_SPEED = 0.02  # m/s: the settled portion is slower than this


class TransportEnv(TableTopEnv):
    task = "transport"

    def __init__(self, *args, particles: bool = True, **kwargs):
        """`particles` False: the containers stay empty (only for timing the same rollout without
        particles, `vglb bench transport`; the granular configs then cannot succeed)."""
        super().__init__(*args, **kwargs)
        self.with_particles = bool(particles)

    def _compile(self, cfg: Config) -> mujoco.MjModel:
        self.portion = cfg.portion() if self.with_particles else None
        n = 0 if self.portion is None else self.portion.count
        plate = ingredients.plate_shape()
        model = scene.build_transport_model(self.shape, plate, TRANSPORT_PLATE, self.portion,
                                            np.c_[np.zeros((n, 2)), 2.0 + 0.1 * np.arange(n)],  # apart until reset
                                            self.timestep)
        ids = [model.body(f"{scene.PARTICLE_PREFIX}{i}").id for i in range(n)]
        joints = [model.joint(f"{scene.PARTICLE_PREFIX}{i}_joint").id for i in range(n)]
        self.particle_bodies = np.array(ids, int)
        self.particle_qadr = np.array([model.jnt_qposadr[j] for j in joints], int)
        self.particle_dofadr = np.array([model.jnt_dofadr[j] for j in joints], int)
        self.plate_xy = np.array(TRANSPORT_PLATE[:2])
        # Each solid piece's faces (normals, offsets; inside where n.x + b < 0), in its body's frame.
        self._faces = {"container": [ConvexHull(part.vertices).equations for part in self.shape.parts],
                       "plate": [ConvexHull(part.vertices).equations for part in plate.parts]}
        return model

    # -- reset -------------------------------------------------------------------------------
    def _place_contents(self) -> None:
        if self.portion is None:
            return
        local = ingredients.portion_lattice(self.shape.params, self.portion.radius)[:self.portion.count]
        if len(local) < self.portion.count:
            raise VglbError(f"{self.portion.count} particles of {2000 * self.portion.radius:.1f} mm do not fit "
                            f"in config {self.config.id}'s container")
        d = self.data
        mujoco.mj_kinematics(self.model, d)
        world = local @ d.xmat[self.obj_body].reshape(3, 3).T + d.xpos[self.obj_body]
        for k, adr in enumerate(self.particle_qadr):
            d.qpos[adr:adr + 3] = world[k]
            d.qpos[adr + 3:adr + 7] = (1.0, 0.0, 0.0, 0.0)

    def _resting(self) -> bool:
        if not super()._resting():
            return False
        if self.portion is None:
            return True
        v = self.data.qvel[self.particle_dofadr[:, None] + np.arange(3)]
        return bool((v * v).sum(1).max() <= PARTICLE_REST_SPEED**2)

    # -- physics -----------------------------------------------------------------------------
    def _check_failure(self, t0: float) -> str | None:
        failure = super()._check_failure(t0)
        if failure is None and self.portion is not None:
            v = self.data.qvel[self.particle_dofadr[:, None] + np.arange(3)]
            if (v * v).sum(1).max() > MAX_OBJECT_SPEED**2:
                return "physics_blowup"
        return failure

    def particle_positions(self) -> np.ndarray:
        return self.data.xpos[self.particle_bodies]

    def transferred(self) -> float | None:
        """The fraction of the portion's mass on the plate (None for a rigid food)."""
        if self.portion is None:
            return None
        p = self.particle_positions()
        over = np.linalg.norm(p[:, :2] - self.plate_xy, axis=1) < ingredients.PLATE_RADIUS
        low = p[:, 2] < TRANSPORT_PLATE[2] + ingredients.PLATE_RIM + 2 * self.portion.radius
        return float(np.mean(over & low & ~self.in_container()))  # equal particles: mass fraction = count fraction

    def in_container(self) -> np.ndarray:
        """Which particles are inside the container (within its rim's radius, between its base
        and rim, in its own frame)."""
        d, sp = self.data, self.shape.params
        local = (self.particle_positions() - d.xpos[self.obj_body]) @ d.xmat[self.obj_body].reshape(3, 3)
        return (np.linalg.norm(local[:, :2], axis=1) < sp["r_top"]) & (np.abs(local[:, 2]) < sp["h"] / 2)

    def breaches(self) -> np.ndarray:
        """Which particles have their centre inside a container or plate piece, or below the table
        top over the table: a particle can only get there through a solid (the physics failed to
        stop it); one that fell off the table's edge is not counted."""
        p = self.particle_positions()
        bad = (p[:, 2] < scene.TABLE_TOP) & np.array([scene.on_table(xy) for xy in p[:, :2]])
        d = self.data
        frames = {"container": (d.xpos[self.obj_body], d.xmat[self.obj_body].reshape(3, 3)),
                  "plate": (np.asarray(TRANSPORT_PLATE, float), np.eye(3))}
        for which, (pos, rot) in frames.items():
            local = (p - pos) @ rot
            for eq in self._faces[which]:
                bad |= np.all(local @ eq[:, :3].T + eq[:, 3] < 0.0, axis=1)
        return bad

    def on_plate(self) -> bool:
        lo, _ = self.object_box()
        centre = self.object_pos()
        return bool(np.linalg.norm(centre[:2] - self.plate_xy) < ingredients.PLATE_RADIUS
                    and lo[2] < TRANSPORT_PLATE[2] + ON_PLATE_HEIGHT)

    def held(self) -> bool:
        return max(self.hand["finger_forces"]) > 0.0

    def end_facts(self) -> dict:
        """What the transport judge reads off the last state (vglb.tasks.outcomes.EpisodeEnd)."""
        return {"held": self.held(), "on_plate": self.on_plate(), "transferred": self.transferred()}

    def _info(self, obs: dict) -> dict:
        info = super()._info(obs)
        moved = self.transferred()
        if moved is None:
            ok = self.config.category == "rigid" and self.on_plate() and not self.held()
        else:
            ok = moved >= TRANSFERRED and self.held()
        info["is_success"] = self.failure is None and ok
        info["transferred"] = moved
        return info
