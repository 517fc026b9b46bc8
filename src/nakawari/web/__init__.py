"""The correction UI: a local web app to fix area matches and preview inbetweens.

:class:`Session` is the project state (pure logic), :func:`open_project` builds one from a
project folder, :func:`create_app` serves it with Starlette. ``nakawari ui`` runs it; see
``docs/ui.md``.
"""

from ._app import MAX_BODY, PROJECT_FILES, create_app
from ._project import FolderStore, default_project_dir, open_project
from ._session import LOW_CONFIDENCE, Conflict, Session, constraints_dict

__all__ = sorted(
    [
        "LOW_CONFIDENCE",
        "MAX_BODY",
        "PROJECT_FILES",
        "Conflict",
        "FolderStore",
        "Session",
        "constraints_dict",
        "create_app",
        "default_project_dir",
        "open_project",
    ]
)
