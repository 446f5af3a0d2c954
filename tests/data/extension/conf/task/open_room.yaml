# The task family open_room.OpenRoom (its schema: OpenRoomConfig in open_room.py).
_target_: open_room.OpenRoom
n: 3
side: 4
seed: ${seed}
human_info: maze_info.txt   # the grid vocabulary is the maze's: the same human-provided prompt text
domain_name: grail_room
