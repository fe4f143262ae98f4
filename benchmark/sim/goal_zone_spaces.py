"""``BatchedWorld``'s goal-zone spaces: a scene whose fast ball nears a goal needs finer
substeps than its space-mates, and moves into a space of its own for the rest of its episode,
its bodies, joints and cached contacts as they are (``benchmark.sim.batched``, shared spaces)."""

from __future__ import annotations

import pymunk

from benchmark.sim import chipmunk as cp


class GoalZoneSpaces:
    """Moving a scene out of its shared space."""

    def _move_out(self, i: int) -> None:
        """Scene i into its own space, for the rest of its episode: its fast ball near a goal
        needs finer substeps (``goal_zone_*``), which in its home space would change its
        space-mates' numbers. Its bodies, shapes and joints move as they are (velocities, bias
        velocities and joint impulses with them), the space takes over the home space's clock
        and last time step (Chipmunk scales cached impulses by the ratio of time steps), and
        the scene's contacts move with it (``_take_contacts``): the shapes keep their hash ids,
        so that the next step matches each contact to its cached impulse as the home space
        would have."""
        home, own = int(self._home[i]), int(self._own_space[i])
        joints, bodies = self._scene_joints(i), self._scene_bodies(i)
        contacts = self._take_contacts(i, home, own)
        hash_ids = {s: cp.hash_id(s) for s in bodies if isinstance(s, pymunk.Shape)}
        self._space_of[i] = own
        self._remove_joints(home, joints)
        self.spaces[home].remove(*bodies)
        cp.move_bodies(self.spaces[home], self.spaces[own], bodies, contacts, hash_ids)
        self._add_joints(own, joints)
        cp.add_contacts(self.spaces[own], contacts)
        self._relayout(home, own)

    def _take_contacts(self, i: int, home: int, own: int) -> list:
        """Copies, for space ``own``, of the contacts between scene i's shapes and anything in
        space ``home`` that the last step used: the ones the next step starts from, which
        removing the shapes drops. Own's walls and goalie stand in for home's."""
        mine = {cp.handle(self._robot_shapes[i]), cp.handle(self._ball_shapes[i])}
        stand_in = {
            cp.handle(a): cp.handle(b)
            for a, b in zip(self._statics[home], self._statics[own], strict=True)
        }
        return cp.copy_contacts(self.spaces[home], mine, stand_in)
