"""The analytic suite imports its helpers (analytic_solutions, dipm_cases) by
name: pytest puts this folder on ``sys.path`` (rootdir-relative imports, no
package)."""
