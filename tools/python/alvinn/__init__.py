"""alvinn from Python: a Gymnasium-style driving environment (SUMO traffic, a 30x32 camera,
the scripted expert's label in every step's info), episode files as numpy arrays, models'
forward and the command line's trainer. Every call runs in a worker process on the same C++
code as the `alvinn` command (README, "From Python")."""

from ._alvinn import __version__
from ._protocol import Error
from .data import Model, Prediction, read_episode, train, write_episode
from .env import (COMMAND_CHANGE_LEFT, COMMAND_CHANGE_RIGHT, COMMAND_COUNT, COMMAND_FOLLOW_LANE,
                  COMMAND_LEFT, COMMAND_RIGHT, COMMAND_STRAIGHT, Env, VectorEnv)

__all__ = ["__version__", "Env", "VectorEnv", "Error", "Model", "Prediction", "read_episode",
           "write_episode", "train", "COMMAND_FOLLOW_LANE", "COMMAND_LEFT", "COMMAND_RIGHT",
           "COMMAND_STRAIGHT", "COMMAND_CHANGE_LEFT", "COMMAND_CHANGE_RIGHT", "COMMAND_COUNT"]
