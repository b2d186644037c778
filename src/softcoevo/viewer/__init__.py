"""The interactive 3-D viewer (`softcoevo view`): one self-contained HTML page of a SAM and its motion.

- :mod:`softcoevo.viewer.source`: what to show (a body, its offsets, the physics) from any SAM file or
  run/results directory, through the loaders of :mod:`softcoevo.bodies` and :mod:`softcoevo.physics`;
- :mod:`softcoevo.viewer.motion`: the engine's recorded voxel positions over the simulated time;
- :mod:`softcoevo.viewer.payload`: the compact data block the page embeds, and its reader;
- :mod:`softcoevo.viewer.page`: the plotly figure and the HTML page around it (plotly.js embedded).
"""
