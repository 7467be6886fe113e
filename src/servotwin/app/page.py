"""The page: Panel widgets and Bokeh plots bound to an Explorer. No logic of its own
beyond moving text between the widgets and the Explorer and drawing what it returns.

Each browser session gets its own Explorer and its own plots. A slider moves one
parameter over two decades about its value (log steps of 12 %); every field takes text
with units as the parameter files do, a bare number in the unit shown beside it.
"""

import asyncio
import io
import math
from html import escape

import numpy as np
import panel as pn
from bokeh.layouts import gridplot
from bokeh.models import ColumnDataSource
from bokeh.plotting import figure

from ..errors import ServotwinError
from . import explorer as explorer_module
from .fields import number_text, text_of
from .scenario import SCENARIO_LABELS
from .traces import STYLES

LIMIT_SIDES = ("limit_hi", "limit_lo")  # the columns of a signal's limit lines
SLIDER_STEPS = 20  # per decade side: 10**(1/20) = 1.122 a step
CSS = """
.st-error {color: #b00020; font-size: 12px; margin: 0 0 4px 0;}
.st-idle {color: #777777; font-size: 11px; margin: 0 0 2px 0;}
.st-table table {border-collapse: collapse; font-size: 13px;}
.st-table td, .st-table th {padding: 2px 8px; border-bottom: 1px solid #e4e4e4;
  text-align: left; vertical-align: top;}
.st-ok {color: #1a7f37; font-weight: bold;}
.st-bad {color: #b00020; font-weight: bold;}
"""


class Page:
    """The widgets and plots of one session, bound to `ex` (an Explorer)."""

    def __init__(self, ex):
        self.ex = ex
        self.busy = False  # set while the page writes widgets, so their watchers rest
        self.model = pn.widgets.RadioButtonGroup(name="model", options=["EHSA", "EMA"],
                                                 value=ex.model.upper(), button_type="primary")
        self.model.param.watch(self._on_model, "value")
        self.upload = pn.widgets.FileInput(accept=".toml", css_classes=["st-upload-params"])
        self.upload.param.watch(self._on_upload, "value")
        self.sheet = pn.widgets.FileInput(accept=".toml", css_classes=["st-upload-datasheet"])
        self.sheet.param.watch(self._on_datasheet, "value")
        self.file_error = _error_pane("file")
        self.downloads = pn.Row(
            _download("parameter file", self._params_file, "st-download-params"),
            _download("run CSV", self._csv_file, "st-download-csv"),
            _download("figure PNG", self._figure_file, "st-download-figure"))
        self.scenario_inputs = pn.Column()
        self.field_inputs = {}  # name -> (input widget, error pane)
        self.shown_errors = {}  # name -> the message its error pane shows
        self.params_column = pn.Column(sizing_mode="stretch_width")
        self.tune_name = pn.widgets.Select(name="slider moves", width=130,
                                           css_classes=["st-tune-name"])
        self.tune_name.param.watch(lambda e: self._centre_slider(), "value")
        self.slider = pn.widgets.DiscreteSlider(name="GAP", options=["1"], value="1",
                                                sizing_mode="stretch_width",
                                                css_classes=["st-slider"])
        self.slider.param.watch(self._on_slider, "value")
        self.status = pn.pane.HTML("", css_classes=["st-status"], sizing_mode="stretch_width")
        self.coefficients = pn.pane.HTML("", css_classes=["st-table", "st-coefficients"])
        self.checks = pn.pane.HTML("", css_classes=["st-table", "st-checks"],
                                   sizing_mode="stretch_width")
        self.plots = pn.pane.Bokeh(sizing_mode="stretch_width")
        self.sources = {}
        self.analyses = self._analyses()
        self._rebuild()

    # layout ---------------------------------------------------------------------------
    def layout(self):
        sidebar = pn.Column(
            "### Servo", self.model,
            pn.pane.Markdown("Upload a parameter file or a datasheet (TOML):", margin=(0, 5)),
            pn.Row(pn.pane.Markdown("parameters", width=85), self.upload),
            pn.Row(pn.pane.Markdown("datasheet", width=85), self.sheet),
            self.file_error,
            pn.pane.Markdown("Download:", margin=(0, 5)), self.downloads,
            "### Scenario", self.scenario_inputs,
            "### Parameters", self.params_column,
            width=400, scroll=True, height_policy="max")
        main = pn.Column(
            pn.pane.Markdown("## servotwin — a full servo beside its equivalent "
                             "mass-spring-damper", margin=(0, 10)),
            pn.Row(self.tune_name, self.slider, sizing_mode="stretch_width"),
            self.status,
            pn.Row(self.plots, pn.Column("### Equivalent (eqs. 4–10)", self.coefficients,
                                         width=330), sizing_mode="stretch_width"),
            "### Validity of the equivalence", self.checks,
            self.analyses, sizing_mode="stretch_width")
        return pn.Row(sidebar, main, sizing_mode="stretch_both")

    def _rebuild(self):
        """Widgets and plots for the Explorer's current model and set."""
        self.busy = True
        try:
            self.model.value = self.ex.model.upper()
            self._build_scenario()
            self._build_fields()
            self._build_plots()
            numeric = [f.name for _, group in self.ex.groups() for f in group
                       if f.choices is None]
            self.tune_name.options = numeric
            self.tune_name.value = "GAP"
        finally:
            self.busy = False
        self._centre_slider()
        self._show()

    def _build_scenario(self):
        rows = []
        for name, label in SCENARIO_LABELS.items():
            box = pn.widgets.TextInput(value=self.ex.texts[name], width=200,
                                       css_classes=[f"st-field-{name}"])
            box.param.watch(lambda e, n=name: self._on_text(n, e.new), "value")
            error = _error_pane(name)
            self.field_inputs[name] = (box, error)
            rows += [pn.Row(_label(name, label, 90), box), error]
        self.scenario_inputs.objects = rows

    def _build_fields(self):
        self.shown_errors = {}
        for name in list(self.field_inputs):
            if name not in SCENARIO_LABELS:
                del self.field_inputs[name]
        cards = []
        for title, group in self.ex.groups():
            rows = []
            for f in group:
                if f.choices is None:
                    box = pn.widgets.TextInput(value=self.ex.texts[f.name], width=130,
                                               css_classes=[f"st-field-{f.name}"])
                else:
                    box = pn.widgets.Select(options=list(f.choices), value=self.ex.texts[f.name],
                                            width=130, css_classes=[f"st-field-{f.name}"])
                box.param.watch(lambda e, n=f.name: self._on_text(n, e.new), "value")
                error = _error_pane(f.name)
                self.field_inputs[f.name] = (box, error)
                rows += [pn.Row(_label(f.name, f.doc, 70), box,
                                pn.pane.HTML(f.unit, width=90, margin=(12, 0, 0, 4))), error]
            cards.append(pn.Card(*rows, title=title, collapsed=False,
                                 sizing_mode="stretch_width"))
        self.params_column.objects = cards

    def _build_plots(self):
        traces = self.ex.traces()
        self.sources, figures = {}, []
        shared = None
        for k, panel in enumerate(traces.panels):
            big = k == 0
            linked = {} if shared is None else {"x_range": shared}
            fig = figure(height=230 if big else 130, sizing_mode="stretch_width",
                         tools="pan,box_zoom,wheel_zoom,reset,save", **linked)
            shared = shared or fig.x_range
            fig.yaxis.axis_label = f"{panel.name} [{panel.unit}]"
            source = ColumnDataSource(_columns(traces.t, panel), name=f"st-source-{panel.name}")
            for j, label in enumerate(panel.lines):
                colour, dash, width = STYLES[panel.kinds[label]]
                fig.line("t", f"y{j}", source=source, legend_label=label, color=colour,
                         line_dash=dash, line_width=width)
            if panel.limit is not None:
                for side in LIMIT_SIDES:
                    fig.line("t", side, source=source, color="#b00020", line_dash="dashed",
                             line_width=1)
            if len(panel.lines) > 1:
                fig.legend.location = "bottom_right" if big else "top_right"
                fig.legend.label_text_font_size = "9pt"
                fig.legend.background_fill_alpha = 0.6
                fig.legend.padding = fig.legend.spacing = 1
            else:  # the axis names the one signal; a legend would cost a redraw's text
                fig.legend.visible = False
            self.sources[panel.name] = source
            figures.append(fig)
        for fig in figures[:-1]:  # one time axis, at the bottom, for the shared range
            fig.xaxis.major_label_text_font_size = "0pt"
        figures[-1].xaxis.axis_label = "t [ms]"
        self.plots.object = gridplot([[f] for f in figures], sizing_mode="stretch_width",
                                     merge_tools=True, toolbar_location="right")

    def _analyses(self):
        self.map_x = pn.widgets.TextInput(name="x axis (NAME:LO:HI, blank: default)", value="",
                                          width=230)
        self.map_y = pn.widgets.TextInput(name="y axis", value="", width=230)
        self.map_n = pn.widgets.IntInput(name="points per axis", value=20, start=2, end=60,
                                         width=120)
        self.map_button = pn.widgets.Button(name="compute the validity map",
                                            button_type="primary", css_classes=["st-map-button"])
        self.map_button.on_click(self._on_map)
        self.map_out = pn.Column(css_classes=["st-map"])
        self.fr_button = pn.widgets.Button(name="compute the frequency response",
                                           button_type="primary", css_classes=["st-fr-button"])
        self.fr_button.on_click(self._on_freqresp)
        self.fr_out = pn.Column(css_classes=["st-freqresp"])
        return pn.Tabs(
            ("Validity map", pn.Column(pn.Row(self.map_x, self.map_y, self.map_n,
                                              self.map_button), self.map_out)),
            ("Frequency response", pn.Column(self.fr_button, self.fr_out)),
            sizing_mode="stretch_width")

    # events ---------------------------------------------------------------------------
    def _on_text(self, name, text):
        if self.busy:
            return
        taken = self.ex.set(name, text)
        if taken and name == self.tune_name.value:
            self._centre_slider()
        self._show()

    def _on_slider(self, event):
        if self.busy:
            return
        name = self.tune_name.value
        self.ex.set(name, event.new)
        self.busy = True
        try:
            self.field_inputs[name][0].value = event.new
        finally:
            self.busy = False
        self._show()

    def _on_model(self, event):
        if self.busy:
            return
        self.ex.set_model(event.new.lower())
        self._rebuild()

    def _on_upload(self, event):
        self._read_file(self.ex.upload_params, self.upload)

    def _on_datasheet(self, event):
        self._read_file(self.ex.upload_datasheet, self.sheet)

    def _read_file(self, reader, widget):
        if widget.value is None:
            return
        try:
            reader(widget.filename or "upload.toml", widget.value)
        except ServotwinError as exc:
            _show_error(self.file_error, str(exc))
            return
        _show_error(self.file_error, "")
        self._rebuild()

    async def _on_map(self, event):
        await self._compute(self.map_button, self.map_out, self._map_view)

    async def _on_freqresp(self, event):
        await self._compute(self.fr_button, self.fr_out, self._freqresp_view)

    async def _compute(self, button, out, view):
        """Run `view` (a long analysis) off the server's event loop, the button showing
        that it works meanwhile."""
        button.loading = True
        try:
            objects = await asyncio.get_running_loop().run_in_executor(None, view)
        except ServotwinError as exc:
            objects = [pn.pane.HTML(f"<p class='st-error'>{esc(exc)}</p>")]
        finally:
            button.loading = False
        out.objects = objects

    def _map_view(self):
        m = self.ex.validity(self.map_x.value, self.map_y.value, self.map_n.value)
        image = explorer_module.png(m.plot())
        csv = m.to_pandas().to_csv(index=False, float_format="%.10g")
        text = "<br>".join(esc(m.boundary(t)) for t in (0.01, 0.05))
        return [pn.pane.HTML(f"<p>{text}</p>", sizing_mode="stretch_width"),
                pn.pane.PNG(image, width=640),
                pn.Row(_download("map PNG", lambda: io.BytesIO(image), "st-download-map",
                                 "validity.png"),
                       _download("map CSV", lambda: io.StringIO(csv), "st-download-map-csv",
                                 "validity.csv"))]

    def _freqresp_view(self):
        fr = self.ex.frequency_response()
        image = explorer_module.png(fr.plot())
        rows = "".join(f"<tr><td>{r['curve']}</td><td>{_band(r['bandwidth_3db'])}</td>"
                       f"<td>{_band(r['bandwidth_90'])}</td></tr>" for r in fr.table())
        table = (f"<div class='st-table'><table><tr><th>curve</th><th>−3 dB</th>"
                 f"<th>−90°</th></tr>{rows}</table></div>")
        return [pn.pane.HTML(table, stylesheets=[CSS]), pn.pane.PNG(image, width=640),
                _download("Bode PNG", lambda: io.BytesIO(image), "st-download-bode",
                          "freqresp.png")]

    # drawing --------------------------------------------------------------------------
    def _centre_slider(self):
        """The slider's steps: two decades about the chosen parameter's value."""
        name = self.tune_name.value
        if not name:
            return
        value = getattr(self.ex.params, name)
        shown = float(text_of(self.ex.params, name))
        self.busy = True
        try:
            if value > 0 and math.isfinite(value):
                options = [number_text(float(f"{shown * 10 ** (k / SLIDER_STEPS):.3g}"))
                           for k in range(-SLIDER_STEPS, SLIDER_STEPS + 1)]
                options[SLIDER_STEPS] = text_of(self.ex.params, name)
                self.slider.options = options
                self.slider.value = options[SLIDER_STEPS]
                self.slider.disabled = False
                unit = self.ex.params.spec(name).display
                self.slider.name = f"{name} [{unit}]" if unit else name
            else:
                self.slider.options = [text_of(self.ex.params, name)]
                self.slider.disabled = True
                self.slider.name = f"{name} = {text_of(self.ex.params, name)}: type a " \
                                   "positive finite value to move it"
        finally:
            self.busy = False

    def _show(self):
        """Redraw everything from the Explorer: plots, numbers, checks, errors."""
        ex = self.ex
        traces = ex.traces()
        with pn.io.hold():
            for panel in traces.panels:
                source = self.sources[panel.name]
                columns = _columns(traces.t, panel)
                if np.array_equal(source.data["t"], columns["t"]):
                    del columns["t"]  # the same time grid: send the curves only
                    source.data.update(columns)
                else:
                    source.data = columns
            self.coefficients.object = _coefficients_html(ex.coefficients())
            self.checks.object = _checks_html(ex.checks(), ex.notes())
            idle = ex.idle()
            for name, (_, pane) in self.field_inputs.items():
                said = _remark(ex.errors.get(name), idle.get(name))
                if self.shown_errors.get(name, "") != said:
                    pane.object, pane.visible = said, bool(said)
                    self.shown_errors[name] = said
            refused = ", ".join(ex.errors)
            self.status.object = (
                f"<span class='st-bad'>not taken: {refused}</span> — the plots show the "
                "last values the library accepted" if refused else
                f"<span class='st-ok'>{ex.model.upper()}</span> run of "
                f"{len(ex.comparison.full.t) - 1} steps; scenario "
                f"<code>{esc(ex.scenario.command or 'no command')}</code>"
                f"{' + load <code>' + esc(ex.scenario.load) + '</code>' if ex.scenario.load else ''}")

    # downloads ------------------------------------------------------------------------
    def _params_file(self):
        self._name(0, f"{self.ex.model}.toml")
        return io.StringIO(self.ex.params_toml())

    def _csv_file(self):
        self._name(1, f"{self.ex.model}_run.csv")
        return io.StringIO(self.ex.csv_text())

    def _figure_file(self):
        self._name(2, f"{self.ex.model}_run.png")
        return io.BytesIO(self.ex.figure_png())

    def _name(self, k, filename):
        self.downloads[k].filename = filename


def esc(text):
    """Library text (a message, a spec) as HTML text: 'dt <= 1e-5 s' stays text."""
    return escape(str(text), quote=True)


def _columns(t, panel):
    """The plot's columns, in float32: half the bytes to send, and more digits than a
    screen shows."""
    data = {"t": t.astype(np.float32)}
    data.update({f"y{j}": y.astype(np.float32) for j, y in enumerate(panel.lines.values())})
    if panel.limit is not None:
        for side, level in zip(LIMIT_SIDES, panel.limit_lines()):
            data[side] = np.full(len(t), np.nan if level is None else level, np.float32)
    return data


def _label(name, doc, width):
    return pn.pane.HTML(f"<b title='{esc(doc)}'>{name}</b>", width=width, margin=(12, 4, 0, 5))


def _error_pane(name):
    # under the field's input, not under its name
    return pn.pane.HTML("", css_classes=["st-remark", f"st-error-{name}"], visible=False,
                        sizing_mode="stretch_width", stylesheets=[CSS], margin=(0, 5, 0, 80))


def _remark(error, idle):
    """What the pane under a field says: the library's error, else why it is idle."""
    if error:
        return f"<div class='st-error'>{esc(error)}</div>"
    return f"<div class='st-idle'>{esc(idle)}</div>" if idle else ""


def _show_error(pane, message):
    pane.object = f"<div class='st-error'>{esc(message)}</div>" if message else ""
    pane.visible = bool(message)


def _download(label, callback, css, filename="download"):
    return pn.widgets.FileDownload(callback=callback, filename=filename, label=label,
                                   button_type="default", css_classes=[css], width=120)


def _coefficients_html(rows):
    def cell(k, v):
        bad = ' class="st-bad"' if k == "limits reached" and v != "none" else ""
        return f"<td data-coef='{k}'{bad}>{esc(v)}</td>"
    body = "".join(f"<tr><th>{k}</th>{cell(k, v)}</tr>" for k, v in rows)
    return f"<style>{CSS}</style><table>{body}</table>"


def _checks_html(checks, notes):
    marks = {True: "<span class='st-ok'>✓</span>", False: "<span class='st-bad'>✗</span>",
             None: "·"}
    body = "".join(f"<tr data-check='{c.name}'><td>{marks[c.ok]}</td><td><b>{c.name}</b></td>"
                   f"<td>{esc(c.value)}</td><td>{esc(c.words)}</td></tr>" for c in checks)
    listed = "".join(f"<li>{esc(n)}</li>" for n in notes)
    notes_html = f"<p><b>notes</b></p><ul class='st-notes'>{listed}</ul>" if notes else \
        "<p class='st-notes'>no notes: the library sees nothing that breaks the equivalence " \
        "on this run</p>"
    return f"<style>{CSS}</style><table>{body}</table>{notes_html}"


def _band(w):
    return "not reached" if not math.isfinite(w) else \
        f"{w:.4g} rad/s ({w / (2 * math.pi):.4g} Hz)"


def session(make_explorer):
    """A function that builds one session's page, for pn.serve."""
    def build():
        pn.state.curdoc.title = "servotwin"
        return Page(make_explorer()).layout()
    return build


def serve(make_explorer, port, address="127.0.0.1", show=False, **kwargs):
    """Serve the page on http://address:port/ until interrupted (or, with
    threaded=True in kwargs, in a thread)."""
    pn.extension(raw_css=[CSS])
    return pn.serve({"/": session(make_explorer)}, port=port, address=address, show=show,
                    title="servotwin", websocket_origin=[f"localhost:{port}",
                                                         f"127.0.0.1:{port}"],
                    verbose=False, **kwargs)
