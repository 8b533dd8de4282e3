// Typeset the math of every page with the bundled KaTeX (no network needed).
// Markdown pages: pymdownx.arithmatex (generic mode) wraps math in .arithmatex elements
// as \( ... \) and \[ ... \]. Lesson pages (mkdocs-jupyter): the notebooks' own $ ... $
// and $$ ... $$ inside .jupyter-wrapper. Code and outputs (<pre>, <code>) are left alone.
(function () {
  "use strict";
  var ARITHMATEX = [
    { left: "\\[", right: "\\]", display: true },
    { left: "\\(", right: "\\)", display: false }
  ];
  var NOTEBOOK = [
    { left: "$$", right: "$$", display: true },
    { left: "\\[", right: "\\]", display: true },
    { left: "$", right: "$", display: false },
    { left: "\\(", right: "\\)", display: false }
  ];
  function typeset() {
    if (typeof renderMathInElement !== "function") { return; }
    var options = { throwOnError: false, strict: "ignore" };
    document.querySelectorAll(".arithmatex").forEach(function (el) {
      options.delimiters = ARITHMATEX;
      renderMathInElement(el, options);
    });
    document.querySelectorAll(".jupyter-wrapper .jp-MarkdownOutput").forEach(function (el) {
      options.delimiters = NOTEBOOK;
      renderMathInElement(el, options);
    });
  }
  if (typeof document$ !== "undefined") {      // Material's page observable
    document$.subscribe(typeset);
  } else if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", typeset);
  } else {
    typeset();
  }
})();
