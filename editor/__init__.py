"""pictoon.editor: expressions and part edits on a cartoon, with undo, and the editor window.

Entry points (import them from their modules; importing this package loads nothing heavy):
`templates.library` / `templates.find_template` (the expression templates, each with `apply`;
`templates/` holds one module a concern, see its docstring), `templates.template_from_edit`
(an edit saved as a template), `ops` (part operations: move, scale, rotate, lines on and off),
`history.Document` (edits with undo), `expressions.Timeline` and `expressions.LiveExpressions`
(key frames and live cues), `session.Editor` (the editor's state and actions, pointer drags
included, without a window), `app.run_editor` (the window around it).
"""
