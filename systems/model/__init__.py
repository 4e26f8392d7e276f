"""What a system is: blocks, connections, their validation and the calling order."""
from .scheduling import Connection, order
from .system import Block, Port, System, SystemError_

__all__ = ["Block", "Connection", "Port", "System", "SystemError_", "order"]
