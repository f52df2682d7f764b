"""One module per endpoint, each an ``APIRouter`` with one documented handler."""
