"""Task registry: each task is a gymnasium env registered by name."""
import gymnasium as gym

MAX_EPISODE_STEPS = {"grasp": 150, "push": 100}  # control steps at 25 Hz
TASK_ENVS = {"grasp": "vglb/Grasp-v0", "push": "vglb/Push-v0"}


def register_envs() -> None:
    for task, env_id in TASK_ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=f"vglb.tasks.tabletop:{task.capitalize()}Env",
                         max_episode_steps=MAX_EPISODE_STEPS[task])


register_envs()
