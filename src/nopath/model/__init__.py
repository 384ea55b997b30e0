"""The robot, its obstacles and the scene: loading, validation, robot builders."""

__all__: list[str] = []
