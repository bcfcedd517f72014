"""Layer 8, report: tables, figures, the assumption registry and the thesis reproduction."""
