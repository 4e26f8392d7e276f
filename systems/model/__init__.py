"""What a system is: blocks, connections, their validation and the calling order."""
from .connection import Connection
from .scheduling import order
from .system import Block, Port, System
from .validation import SystemError_, validate

__all__ = ["Block", "Connection", "Port", "System", "SystemError_", "order", "validate"]
