"""The application shell: the main window, its actions and menus, its status line and
messages, the file flows, launch and main.

:class:`~splineskin.app.shell.window.MainWindow` builds the document, the canvas and the panels
beside each other and wires their signals; beside it, ``menus`` (``Actions``, ``Menus``, the
toolbar), ``status`` (``StatusLine``) and ``messages`` (``Reporter``, the warning relay) each
own their piece. ``files`` holds the file flows, ``launch`` is the ``splineskin`` console entry
(the headless subcommands or the editor) and ``bench_gui`` the GUI benchmark (``bench --gui``).
"""
