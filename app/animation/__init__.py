"""Animation in the editor: the timeline dock, the onion skin, the poses panel and animation export.

The keys themselves live in the document (``splineskin.app.model.animation``); these widgets show
and edit them through the document's methods and signals.
"""
