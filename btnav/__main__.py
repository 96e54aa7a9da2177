from btnav.cli import main

raise SystemExit(main())
