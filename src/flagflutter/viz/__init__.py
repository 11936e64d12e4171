"""Pictures that move and files for ParaView (layer 5: over the models, under report and cli).

* :mod:`.motion`: the plate and its wake over time (:class:`~.motion.Motion`) from a flutter
  mode, a cubic-model limit cycle or a large-amplitude run;
* :mod:`.animation`: 3D animations of a motion, GIF (Pillow) or MP4 (ffmpeg);
* :mod:`.lattice_states`: the lattices' circulations over time (the linear model's aerodynamic
  states, the 3D ring lattice replayed along a large-amplitude march);
* :mod:`.paraview`: the lattice and wake over time as VTK files (meshio: one .vtu a step and a
  .pvd collection).
"""
