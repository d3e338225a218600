"""The application shell: the main window, its menus and actions, file dialogs, launch and main.

:class:`~splineskin.app.shell.window.MainWindow` builds the document, the canvas and the panels
beside each other and wires their signals; ``launch`` is the ``splineskin`` console entry (the
headless subcommands or the editor) and ``bench_gui`` the GUI benchmark (``bench --gui``).
"""
