"""Map file loaders, one module per format; `ncrrt.load_map` picks one by file suffix.

- `ros`: ROS map_server / nav2 YAML + image (.yaml, .yml): metres, y up.
- `movingai`: MovingAI benchmark grids (.map) and their query files (.scen): cells, y down.
- `image`: grey or colour images (PNG, PGM, BMP, JPEG) and arrays: pixels, y down.
"""
